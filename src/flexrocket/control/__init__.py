"""Control-design plants: linear state-space models with sensors and actuators on the structure."""
