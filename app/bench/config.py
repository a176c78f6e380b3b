"""What a bench run measures (counts, seeds, sweeps) and the paper's published numbers."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

#: The paper's numbers (Suomalainen & Kyrki 2016, Table I and Fig. 5), shown beside ours.
PAPER = {
    "direction_error": {  # Table I, batches of 4, against straight down [deg]
        "funnel": {"mean": 12.3, "std": 7.9},
        "valley-direct": {"mean": 4.6, "std": 1.3},
        "valley-indirect": {"mean": 6.6, "std": 1.5},
    },
    "theta": {"min_direct": 11.4, "max_indirect": 5.4, "threshold": 8.4},  # Fig. 5
    "batch_size": "2..5 tried: clear gains up to 4, little from 4 to 5",
    "reproduction": "from any start whose trajectory led through the funnel opening the tool "
                    "reached the bottom",
    "n_demos": 30,
}


@dataclass(frozen=True)
class Setup:
    """A set of scripted demonstrations: scene, teacher style, the truth it is scored against."""

    name: str  # e.g. "valley-direct"
    scene: str  # registry name
    style: str  # "direct" | "indirect"
    two_sided: bool  # alternate the valley's sides (each batch holds 2 of each, as the paper)
    reference: str  # what the direction error is measured against (for the report)


SETUPS = (
    Setup("valley-direct", "valley", "direct", True, "straight down"),
    Setup("valley-indirect", "valley", "indirect", True, "straight down"),
    Setup("funnel", "funnel", "direct", False, "straight down"),
    Setup("funnel-tilted", "funnel-tilted", "direct", False, "the funnel's axis"),
)
SETUP_BY_NAME = {s.name: s for s in SETUPS}

#: Which demonstrations teach each reproduction scene (spec from one batch).
REPRODUCTION_SCENES = {"valley": "valley-direct", "funnel": "funnel",
                       "funnel-tilted": "funnel-tilted"}


@dataclass(frozen=True)
class BenchConfig:
    """Counts of a run. ``full()`` is the documented run (under 10 min on 2 cores), ``quick()``
    under 2 min, ``tiny()`` for tests. Every section uses the human-like teacher and force
    segmentation; ``teacher="scripted"`` re-runs the whole bench with the scripted teacher."""

    name: str = "full"
    seed: int = 2016
    teacher: str = "human"  # scenes.teacher.TEACHERS
    n_demos: int = 60  # per setup (the paper: 30); batches of 4 in the order taught
    batch_size: int = 4  # the paper's
    batch_sizes: tuple[int, ...] = (2, 3, 4, 5)
    noise_deg: float = 6.0  # human teacher: RMS aim error [deg] (scripted: force-direction noise)
    noise_levels: tuple[float, ...] = (0.0, 6.0, 12.0, 20.0)
    noise_demos: int = 24  # per level and setup
    noise_setups: tuple[str, ...] = ("valley-direct", "valley-indirect", "funnel")
    folds: int = 5  # θ judged out of sample: k-fold over the batches, stratified by setup
    #: the default axis count (θ⊥) on fresh demonstrations, per setup (issue 19: 40 batches)
    heldout_demos: int = 160
    grid: int = 11  # reproduction starts: grid × grid over the start plane
    outside_starts: int = 24  # per scene, just beyond the opening's rim (reproduction)
    reproduction_specs: int = 5  # specs (first taught batches) replayed from spec_starts starts
    spec_starts: int = 6  # inside starts per spec and scene
    reproduction_scenes: tuple[str, ...] = tuple(REPRODUCTION_SCENES)
    frictions: tuple[float, ...] = (0.1, 0.3, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1,
                                    1.15, 1.2, 1.3, 1.5)
    friction_starts: int = 12  # valid starts per friction value and scene
    friction_scenes: tuple[str, ...] = ("valley", "funnel")
    #: the friction study (issue 20): demonstrations taught at each μ, per setup (Table I's
    #: seeds; at the scenes' μ 0.25 Table I's own first ones), every estimator
    friction_study_mus: tuple[float, ...] = (0.1, 0.25, 0.5)
    friction_study_demos: int = 24
    friction_study_setups: tuple[str, ...] = ("valley-direct", "valley-indirect", "funnel",
                                              "funnel-tilted")
    aim_goal_demos: int = 16  # per scene: the scripted teacher aiming at the goal (sanity)
    aim_goal_scenes: tuple[str, ...] = ("valley", "funnel")
    speed_steps: int = 5000  # physics steps timed per speed measurement
    speed_replays: int = 64  # replays timed on all workers
    learn_demos: int = 1000  # learning time measured over this many demonstrations
    extra_seeds: int = 2  # Table I and Fig. 5 again with seeds seed+1 .. seed+extra_seeds
    seed_demos: int = 30  # per setup and extra seed (the paper's 30)
    six_d_demos: int = 16  # peg-in-hole: scripted demonstrations tilted up to 15° (issue 14)
    six_d_starts: int = 24  # peg-in-hole: tilted replay starts per controller (0: no 6-D part)
    six_d_seed: int = 14  # app.bench.six_d's default, so its script and the bench agree
    phases_demos: int = 16  # trough-notch demonstrations per teacher (issue 21; 0: no part)
    phases_starts: int = 24  # inside starts, the chain and the single spec each
    phases_teachers: tuple[str, ...] = ("human", "scripted")  # the bench's teacher first
    #: the crested valley (issue 19): demonstrations, specs of the first batches, grid × grid
    #: inside starts (0 demonstrations: no part)
    axis_scene_demos: int = 24
    axis_scene_specs: int = 5
    axis_scene_grid: int = 5
    workers: int = 2  # processes (or a local Ray's CPUs) for the simulations
    engine: str = "local"  # app.fanout.ENGINES: local processes or Ray
    address: str | None = None  # a Ray cluster to run on (engine "ray")
    rerun: str | None = None  # folder for Rerun recordings of the replays
    extra: dict = field(default_factory=dict)

    @classmethod
    def full(cls, **kw) -> "BenchConfig":
        return replace(cls(), **kw)

    @classmethod
    def quick(cls, **kw) -> "BenchConfig":
        return replace(cls(name="quick", n_demos=20, noise_levels=(0.0, 20.0), noise_demos=8,
                           grid=5, outside_starts=8, reproduction_specs=3, spec_starts=2,
                           frictions=(0.3, 0.7, 0.95, 1.05, 1.3, 1.5), friction_starts=4,
                           friction_study_demos=8, aim_goal_demos=8, speed_steps=2000,
                           speed_replays=4, learn_demos=1000, extra_seeds=1, seed_demos=8,
                           six_d_demos=4, six_d_starts=4, phases_demos=8, phases_starts=8,
                           heldout_demos=16, axis_scene_demos=8, axis_scene_specs=2,
                           axis_scene_grid=3), **kw)

    @classmethod
    def tiny(cls, **kw) -> "BenchConfig":
        """For tests: every section runs, on a handful of simulations."""
        return replace(cls(name="tiny", n_demos=8, batch_sizes=(2, 4), noise_levels=(0.0, 10.0),
                           noise_demos=4, noise_setups=("valley-direct",), folds=2, grid=3,
                           outside_starts=4, reproduction_specs=2, spec_starts=1,
                           reproduction_scenes=("funnel",),
                           frictions=(0.5, 1.5), friction_starts=1, friction_scenes=("funnel",),
                           friction_study_demos=4, friction_study_mus=(0.1, 0.25),
                           friction_study_setups=("funnel",),
                           aim_goal_demos=4, aim_goal_scenes=("funnel",),
                           speed_steps=300, speed_replays=2, learn_demos=40,
                           extra_seeds=1, seed_demos=4, six_d_demos=4, six_d_starts=1,
                           phases_demos=4, phases_starts=1, phases_teachers=(),
                           heldout_demos=4, axis_scene_demos=4, axis_scene_specs=1,
                           axis_scene_grid=1), **kw)

    def to_dict(self) -> dict:
        return asdict(self)
