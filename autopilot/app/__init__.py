"""Composition root of the autopilot process: command line, links, executive."""
