//! What every swivel node shares: kinematics, SE(2) helpers, grids, map I/O, typed configuration.
