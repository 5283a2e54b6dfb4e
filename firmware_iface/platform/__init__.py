"""Platform services both processes use: clocks, real-time scheduling, process control, the frame-log writer."""
