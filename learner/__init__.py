"""Comply's learner: the method of Suomalainen & Kyrki (IROS 2016) in pure numpy/scipy.

The method is in this package's modules, its file formats and their hardening in
:mod:`learner.formats`, which the method never imports. This package never imports a simulator,
a UI or a geometry package (a test holds both lines).
"""

__version__ = "0.1.0"

from .demonstration import Demonstration  # noqa: E402
from .errors import ComplyError, DemonstrationError, FileFormatError, LearningError  # noqa: E402
from .formats.chain_json import LearnedChain, load_any_spec  # noqa: E402
from .formats.chain_learning import learn_phases  # noqa: E402
from .formats.learning import learn  # noqa: E402
from .formats.spec_json import LearnedSpec, load_spec, save_spec  # noqa: E402
from .motion import DemoReport, MotionConfig, judge  # noqa: E402
from .segmentation import SegmentationConfig, contact_mask, contact_phase  # noqa: E402

__all__ = [
    "ComplyError", "DemoReport", "Demonstration", "DemonstrationError", "FileFormatError",
    "LearnedChain", "LearnedSpec", "LearningError", "MotionConfig", "SegmentationConfig",
    "contact_mask", "contact_phase", "judge", "learn", "learn_phases", "load_any_spec",
    "load_spec", "save_spec", "__version__",
]
