"""Benchmarks run by `auv-hil bench NAME`. Each module NAME.py has configure(parser) and run(args)."""
