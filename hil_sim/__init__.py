"""The vehicle side of the bench: 6-DOF plant, environment, sensors, HIL server, runner, tools."""
