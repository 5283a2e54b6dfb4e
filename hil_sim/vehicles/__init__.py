"""Vehicle files (TOML data, read by hil_sim.vehicle.load_vehicle). A package so the .toml files install."""
