//! The camera-heading NMPC: RK4 multiple shooting, Gauss-Newton SQP/RTI on a persistent Clarabel solver (DESIGN §4).
