"""Sub-commands of `auv-hil` and `auv-sim`: each module has configure(parser) and run(args) -> int."""
