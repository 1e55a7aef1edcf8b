//! swivel's evaluation: the paper's metrics (BAC, ATE, loops/m, wheel rotation/m, entropy), time
//! bucketing, tables and plots (DESIGN §7).
