//! Validation of a whole configuration: each section's own rules, then the cross-section ones.

use super::validate::ConfigViolation;
use super::{Config, Section};

impl Config {
    pub(crate) fn validate(&self) -> Result<(), ConfigViolation> {
        self.robot
            .validate()
            .map_err(|v| v.in_section(Section::Robot))?;
        self.sensors
            .validate()
            .map_err(|v| v.in_section(Section::Sensors))?;
        self.estimation
            .validate()
            .map_err(|v| v.in_section(Section::Estimation))?;
        self.nmpc
            .validate()
            .map_err(|v| v.in_section(Section::Nmpc))?;
        self.planner
            .validate()
            .map_err(|v| v.in_section(Section::Planner))?;
        self.rt.validate().map_err(|v| v.in_section(Section::Rt))?;
        self.validate_across_sections()
    }

    fn validate_across_sections(&self) -> Result<(), ConfigViolation> {
        use Section::{Estimation, Nmpc, Planner, Rt, Sensors};
        let imu = &self.sensors.imu;
        let camera = &self.sensors.camera;

        // Two samples taken at the same instant can differ by up to twice the jitter; a tighter
        // tolerance would leave them unpaired. Past half a period a sample could pair with the
        // other stream's neighbouring sample instead.
        let tolerance = self.estimation.camera_ekf.imu_pairing_tolerance;
        if tolerance < 2.0 * imu.timestamp_jitter {
            return Err(ConfigViolation::new(
                Estimation,
                "camera_ekf.imu_pairing_tolerance",
                format!(
                    "must be >= 2 × sensors.imu.timestamp_jitter ({} s), got {tolerance}",
                    2.0 * imu.timestamp_jitter
                ),
            )
            .or(
                Sensors,
                "imu.timestamp_jitter",
                format!(
                    "must be <= estimation.camera_ekf.imu_pairing_tolerance / 2 ({} s), got {}",
                    tolerance / 2.0,
                    imu.timestamp_jitter
                ),
            ));
        }
        if 2.0 * tolerance * imu.rate_hz >= 1.0 {
            return Err(ConfigViolation::new(
                Estimation,
                "camera_ekf.imu_pairing_tolerance",
                format!(
                    "must be < half the period of sensors.imu.rate_hz ({} Hz), got {tolerance}",
                    imu.rate_hz
                ),
            )
            .or(
                Sensors,
                "imu.rate_hz",
                format!(
                    "must be < 1 / (2 estimation.camera_ekf.imu_pairing_tolerance) ({} Hz), got {}",
                    0.5 / tolerance,
                    imu.rate_hz
                ),
            ));
        }

        // The map and the view utility cannot use depth the camera does not deliver.
        let grid = &self.planner.grid;
        let exploration = &self.planner.exploration;
        for (field, value) in [
            ("grid.range_max", grid.range_max),
            ("exploration.camera_depth", exploration.camera_depth),
        ] {
            at_most(
                (Planner, field, value),
                (Sensors, "camera.depth_max", camera.depth_max),
            )?;
        }
        at_most(
            (Sensors, "camera.depth_min", camera.depth_min),
            (Planner, "grid.range_min", grid.range_min),
        )?;
        at_most(
            (Planner, "exploration.fov_deg", exploration.fov_deg),
            (Sensors, "camera.hfov_deg", camera.hfov_deg),
        )?;

        // The solve must leave room in the tick for estimation and publishing.
        let period = 1.0 / self.rt.loop_rate_hz;
        if self.nmpc.solve_deadline >= period {
            return Err(ConfigViolation::new(
                Nmpc,
                "solve_deadline",
                format!(
                    "must be < the period of rt.loop_rate_hz ({} Hz), got {}",
                    self.rt.loop_rate_hz, self.nmpc.solve_deadline
                ),
            )
            .or(
                Rt,
                "loop_rate_hz",
                format!(
                    "must be < 1 / nmpc.solve_deadline ({} Hz), got {}",
                    1.0 / self.nmpc.solve_deadline,
                    self.rt.loop_rate_hz
                ),
            ));
        }

        // The NMPC solves once per control tick and shifts its warm start by solve_period/dt
        // stages: a period that is not the tick's would run the warm start too fast or too slow.
        let tick = 1.0 / self.rt.loop_rate_hz;
        if (self.nmpc.solve_period - tick).abs() > 1e-9 * tick {
            return Err(ConfigViolation::new(
                Nmpc,
                "solve_period",
                format!(
                    "must equal the period of rt.loop_rate_hz ({tick} s), got {}",
                    self.nmpc.solve_period
                ),
            )
            .or(
                Rt,
                "loop_rate_hz",
                format!(
                    "must be 1 / nmpc.solve_period ({} Hz), got {}",
                    1.0 / self.nmpc.solve_period,
                    self.rt.loop_rate_hz
                ),
            ));
        }

        // A watchdog shorter than its stream's period would zero the command between two
        // perfectly punctual messages.
        let stale = &self.rt.stale;
        for (field, age, rate_section, rate_field, rate) in [
            (
                "stale.wheel_encoders",
                stale.wheel_encoders,
                Sensors,
                "wheel_encoders.rate_hz",
                self.sensors.wheel_encoders.rate_hz,
            ),
            (
                "stale.camera_encoder",
                stale.camera_encoder,
                Sensors,
                "camera_encoder.rate_hz",
                self.sensors.camera_encoder.rate_hz,
            ),
            ("stale.imu", stale.imu, Sensors, "imu.rate_hz", imu.rate_hz),
            (
                "stale.obstacles",
                stale.obstacles,
                Planner,
                "obstacle_rate_hz",
                self.planner.obstacle_rate_hz,
            ),
        ] {
            if age * rate <= 1.0 {
                return Err(ConfigViolation::new(
                    Rt,
                    field,
                    format!(
                        "must be longer than one period of {rate_section}.{rate_field} \
                         ({rate} Hz), got {age}"
                    ),
                )
                .or(
                    rate_section,
                    rate_field,
                    format!("must be > 1 / rt.{field} ({} Hz), got {rate}", 1.0 / age),
                ));
            }
        }
        Ok(())
    }
}

/// `low <= high` for two keys in (possibly) different sections.
fn at_most(
    (low_section, low_field, low): (Section, &str, f64),
    (high_section, high_field, high): (Section, &str, f64),
) -> Result<(), ConfigViolation> {
    if low <= high {
        return Ok(());
    }
    Err(ConfigViolation::new(
        low_section,
        low_field,
        format!("must be <= {high_section}.{high_field} ({high}), got {low}"),
    )
    .or(
        high_section,
        high_field,
        format!("must be >= {low_section}.{low_field} ({low}), got {high}"),
    ))
}
