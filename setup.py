"""The one compiled part: the MuJoCo-dynamics control periods (scenes/compiled/*.c).

Everything else is in pyproject.toml. ``pip install -e .`` (or ``pip install .``) builds
``scenes/_control_periods*.so`` with the C compiler; it is a plain shared library, no Python
header and no MuJoCo header needed, which :mod:`scenes.compiled_control` loads with ctypes.
``python3 setup.py build_ext --inplace`` builds it in a checkout run with ``PYTHONPATH``.
"""

from setuptools import Extension, setup

SOURCES = ["scenes/compiled/control_periods.c", "scenes/compiled/impedance_law.c",
           "scenes/compiled/null_space.c"]

# -ffp-contract=off: no fused multiply-adds, so the torques round the same on every x86-64 CPU
# optional=True: without a C compiler the install still succeeds; dynamics="mujoco-compiled" then
# says in one line that it is not built (the default replays never need it)
setup(ext_modules=[Extension("scenes._control_periods", SOURCES, libraries=["m"], optional=True,
                             depends=["scenes/compiled/impedance.h"],
                             extra_compile_args=["-std=c99", "-O2", "-ffp-contract=off"])])
