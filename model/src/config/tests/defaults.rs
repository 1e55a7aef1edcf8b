//! The compiled-in defaults load and hold the reference's values.

use super::super::estimation::StateField::{Ax, Ay, Vx, Vy, Vyaw, X, Y};
use super::super::{Config, ConfigSources, Scenario, Section};

#[test]
fn base_configuration_alone_is_scenario_hh() {
    let base = Config::load(&ConfigSources::default()).unwrap();
    assert_eq!(base.scenario, Scenario::Hh);
    assert_eq!(base, Config::default_for(Scenario::Hh));
    assert_eq!(base, Config::default());
}

#[test]
fn nmpc_defaults_are_the_reference_values() {
    let nmpc = Config::default().nmpc;
    assert_eq!((nmpc.horizon, nmpc.dt), (20, 0.1));
    for weight in [
        nmpc.q_vel_x,
        nmpc.q_vel_y,
        nmpc.q_vel_yaw_robot,
        nmpc.q_vel_yaw_cam,
    ] {
        assert_eq!(weight, 150.0);
    }
    assert_eq!(
        (nmpc.q_x, nmpc.q_y, nmpc.q_yaw, nmpc.q_obs),
        (120.0, 120.0, 150.0, 3.0)
    );
    for limit in [
        nmpc.v_x_max,
        nmpc.v_y_max,
        nmpc.v_tr_max,
        nmpc.v_yaw_rob_max,
        nmpc.v_yaw_cam_max,
        nmpc.v_rot_max,
    ] {
        assert_eq!(limit, 1.0);
    }
    assert_eq!((nmpc.min_dist, nmpc.obstacle_discard_dist), (0.27, 0.05));
    assert_eq!((nmpc.max_sqp_iterations, nmpc.kkt_tolerance), (5, 0.01));
    assert_eq!((nmpc.dist_tolerance, nmpc.angle_tolerance), (0.2, 0.1));
    assert_eq!(
        (nmpc.heading_blend_near, nmpc.heading_blend_far),
        (6.0, 0.5)
    );
    assert_eq!((nmpc.oscillation_timeout, nmpc.invalid_timeout), (1.0, 1.0));
}

#[test]
fn estimation_defaults_mirror_the_papers_robot_localization_setup() {
    let estimation = Config::default().estimation;
    let robot = &estimation.robot_ekf;
    assert_eq!(robot.wheel_odom.fuse, [Vx, Vy, Vyaw]);
    assert_eq!(robot.icp_odom.fuse, [Vx, Vy, Vyaw]);
    assert_eq!(robot.imu_base.fuse, [Vyaw, Ax, Ay]);
    assert_eq!(robot.imu_camera.fuse, [Ax, Ay]);
    assert_eq!(robot.loc_fix.fuse, [X, Y]);
    assert_eq!(
        (robot.process_noise.x, robot.process_noise.yaw),
        (0.002, 0.005)
    );
    assert_eq!(robot.initial_covariance, 1e-9);
    assert_eq!(estimation.camera_ekf.differential_imu_variance, 0.01);
    assert!(estimation.merged);
}

#[test]
fn sensor_robot_and_planner_defaults_are_the_reference_values() {
    let config = Config::default();
    let (robot, sensors, planner) = (&config.robot, &config.sensors, &config.planner);
    assert_eq!((robot.wheel_radius, robot.base_radius), (0.04, 0.17));
    let pid = &robot.camera_joint.pid;
    assert_eq!(
        (pid.kp, pid.ki, pid.kd, pid.output_limit),
        (0.9, 7.0, 0.0, 1.0)
    );
    assert_eq!(
        (sensors.imu.rate_hz, sensors.camera_encoder.ticks_per_rev),
        (150.0, 1000)
    );
    assert_eq!((sensors.lidar.beams, sensors.lidar.range_max), (360, 50.0));
    assert_eq!(
        (sensors.camera.width_px, sensors.camera.hfov_deg),
        (848, 69.4)
    );
    let grid = &planner.grid;
    assert_eq!(
        (grid.cell_size, grid.prob_hit, grid.prob_miss),
        (0.05, 0.8, 0.4)
    );
    assert_eq!((grid.clamp_min, grid.clamp_max), (0.001, 0.999));
    assert_eq!(
        (planner.slam.min_inliers, planner.slam.optimize_max_error),
        (15, 3.0)
    );
    let exploration = &planner.exploration;
    assert_eq!(
        (exploration.max_paths, exploration.utility_decay),
        (4, 0.25)
    );
    assert_eq!(config.rt.loop_rate_hz, 100.0);
}

#[test]
fn sections_have_unique_names() {
    for section in Section::ALL {
        assert_eq!(Section::from_name(section.name()), Some(section));
    }
    assert_eq!(Section::from_name("world"), None);
}
