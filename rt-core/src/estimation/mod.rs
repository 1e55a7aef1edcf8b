//! State estimation of the control node: the robot EKF, the camera EKF with the differential IMU, and the merged estimate (DESIGN §4).
