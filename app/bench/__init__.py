"""``comply bench``: the paper's claims checked in our simulation, beside the paper's numbers.

One module per section of the report (Suomalainen & Kyrki, IROS 2016):

| section | module |
|---|---|
| the demonstrations, what the learner left out | :mod:`app.bench.demos` |
| contact quality of the bench's own demonstrations | :mod:`app.bench.contact` |
| Table I, direction error per setup and estimator; what batching does | :mod:`app.bench.table1` |
| Fig. 5, θ of valley direct against indirect; threshold in and out of sample | :mod:`app.bench.theta` |
| force segmentation against the simulator's contact flag | :mod:`app.bench.segmentation` |
| the learner's warnings; a teacher who aims at the goal | :mod:`app.bench.sanity` |
| batch size 2..5 | :mod:`app.bench.batch_size` |
| reproduction: learned impedance, isotropic and stiff baselines | :mod:`app.bench.reproduction` |
| the teacher's aim error | :mod:`app.bench.noise` |
| friction against Eq. 13, tan(α) = μ | :mod:`app.bench.friction` |
| speed: steps/s against raw ``mj_step``, replays/s | :mod:`app.bench.speed` |
| repeatability of Table I and Fig. 5 over seeds | :mod:`app.bench.seeds` |

Every demonstration comes from a simulated teacher (:mod:`scenes`; the human-like one by
default), seeded, so a run is reproducible; the simulation is spread over worker processes
(:mod:`app.bench.parallel`). Every spec is learned from force and position only, as a robot's
data would be; the simulator's truth (contact flag, goal, expected direction, the teacher's own
flags) only scores and diagnoses. :mod:`app.bench.demos` makes the seeded demonstration sets and
their batches, :mod:`app.bench.stats` the intervals, :mod:`app.bench.runner` runs the sections,
:mod:`app.bench.tables` turns results into rows, :mod:`app.bench.report` prints them and writes
``report.md``, ``results.json`` and the Rerun recordings, :mod:`app.bench.plots` the PNG figures.
Nothing is hard-coded except the paper's published numbers (:data:`app.bench.config.PAPER`),
which are always shown *beside* ours, labelled.
"""
