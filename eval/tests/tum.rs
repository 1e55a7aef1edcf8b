//! TUM trajectory reading and writing: comments, separators, exact round trips, errors naming the
//! file and line.

use eval::tum::{TumError, TumPose, parse_tum, read_tum, to_tum_string, write_tum};

#[test]
fn parses_comments_blank_lines_and_commas() {
    let text = "# t x y z qx qy qz qw\n1.5 1 2 3 0 0 0 1\n\n  2.0,4,5,6,0,0,0.5,0.8660254\n";
    let poses = parse_tum("a.tum", text).unwrap();
    assert_eq!(poses.len(), 2);
    assert_eq!(
        poses[0],
        TumPose {
            t: 1.5,
            p: [1.0, 2.0, 3.0],
            q: [0.0, 0.0, 0.0, 1.0]
        }
    );
    assert_eq!(poses[1].p, [4.0, 5.0, 6.0]);
    assert_eq!(poses[1].q[3], 0.8660254);
}

#[test]
fn errors_name_file_line_and_field() {
    let text = "# header\n0 0 0 0 0 0 0 1\n\n1 0 0 x 0 0 0 1\n";
    let err = parse_tum("run/slam.tum", text).unwrap_err();
    match &err {
        TumError::Number {
            path,
            line,
            field,
            text,
        } => {
            assert_eq!(path, "run/slam.tum");
            assert_eq!(*line, 4);
            assert_eq!(*field, "tz");
            assert_eq!(text, "x");
        }
        other => panic!("wrong error {other:?}"),
    }
    assert!(
        err.to_string().starts_with("run/slam.tum:4: field tz"),
        "{err}"
    );

    let err = parse_tum("g.tum", "0 0 0 0 0 0 0 1\n1 2 3\n").unwrap_err();
    assert!(
        matches!(
            err,
            TumError::FieldCount {
                line: 2,
                found: 3,
                ..
            }
        ),
        "{err:?}"
    );
    let err = parse_tum("g.tum", "0 0 0 0 0 0 0 1 9\n").unwrap_err();
    assert!(
        matches!(
            err,
            TumError::FieldCount {
                line: 1,
                found: 9,
                ..
            }
        ),
        "{err:?}"
    );
    let err = parse_tum("g.tum", "\n\n0 NaN 0 0 0 0 0 1\n").unwrap_err();
    assert!(
        matches!(
            err,
            TumError::NotFinite {
                line: 3,
                field: "tx",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn write_then_read_is_exact() {
    let poses = vec![
        TumPose {
            t: 0.1,
            p: [1.0 / 3.0, -2.5e-7, 0.0],
            q: [0.0, 0.0, (0.3f64).sin(), (0.3f64).cos()],
        },
        TumPose {
            t: 12345.678901234,
            p: [-7.0, 1e10, 3.25],
            q: [0.1, 0.2, 0.3, 0.9],
        },
    ];
    assert_eq!(parse_tum("mem", &to_tum_string(&poses)).unwrap(), poses);

    let dir = std::env::temp_dir().join(format!("eval-tum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("traj.tum");
    write_tum(&path, &poses).unwrap();
    assert_eq!(read_tum(&path).unwrap(), poses);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_file_names_the_path() {
    let err = read_tum(std::path::Path::new("/nonexistent/dir/gt.tum")).unwrap_err();
    assert!(matches!(err, TumError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/dir/gt.tum"), "{err}");
}
