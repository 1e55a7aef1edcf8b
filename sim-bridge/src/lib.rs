//! swivel's simulation node: the world, the robot plant, its sensors and their noise (DESIGN §5).
