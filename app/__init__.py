"""Comply's browser studio and command line: the only layer that knows the browser."""
