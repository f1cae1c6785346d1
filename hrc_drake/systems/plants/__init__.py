"""Plants that are not MultibodyPlants (the DC motor of 001 §5)."""
