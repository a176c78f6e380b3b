"""Multi-phase tasks (issue 21, after Suomalainen et al. 2018, arXiv 1809.00686): a task made of
several compliant motions in sequence, segmented from the wrench and the motion, each phase
learned by the single-phase method, replayed as a chain that moves on from measurements.

- :mod:`.features`: what a robot measures, per in-contact sample, as the observation the
  segmentation models (the force's direction, the velocity over a short window), offline and
  online;
- :mod:`.model`: the fitted hidden Markov model (:class:`~.model.PhaseModel`, two states per
  phase: moving and still), its emission densities and the forward algorithm;
- :mod:`.fit`: fitting it by EM over a batch (``hmmlearn``, an optional extra imported only
  there), the number of phases by BIC, decoding each demonstration;
- :mod:`.segment`: a batch cut into phases, with the checks of bad input (a demonstration
  missing a phase, phases in another order, fewer demonstrations than phases);
- :mod:`.transition`: the learned rule that ends a phase in a replay (the forward probability of
  the phase's end), :class:`~.transition.PhaseTracker` running it online.

The chain spec itself and ``learner.learn_phases`` (which calls ``learner.learn`` on every
phase) are in :mod:`learner.formats.chain_json` and :mod:`learner.formats.chain_learning`.
docs/method.md ("Multi-phase tasks") has the decisions and their measurements.
"""
