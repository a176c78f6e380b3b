"""One module per ``comply`` sub-command; each has ``register(subparsers)`` and ``run(args)``."""
