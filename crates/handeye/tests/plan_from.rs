//! Planning from a user's joint table (`plan --from`) and near a start configuration
//! (`plan --near`), on the UR5e test cell: infeasible rows are reported by id with the reason,
//! the chosen stations are the table's feasible rows, and every station stays within the
//! distance of the start.
#![cfg(feature = "images")]

use handeye::motion::Setup;
use handeye::plan::{Feasibility, Near, PlanOptions, feasible_candidates, plan};

#[path = "common/plan_cell.rs"]
mod plan_cell;

fn options(stations: usize) -> PlanOptions {
    PlanOptions {
        stations,
        seed: 5,
        candidates: 60,
        random_plans: 10,
        ..PlanOptions::default()
    }
}

#[test]
fn a_joint_table_is_planned_from_and_its_infeasible_rows_reported_by_id() {
    let cell = plan_cell::cell(Setup::EyeInHand);
    let drawn = feasible_candidates(&cell, &options(6)).unwrap();
    let mut rows: Vec<(String, Vec<f64>)> = drawn
        .stations
        .iter()
        .enumerate()
        .map(|(k, s)| (format!("row{k:03}"), s.joints.clone()))
        .collect();
    // Outside the UR5e's wrist limit (±360°), and the camera turned away from the board.
    let mut beyond = rows[0].1.clone();
    beyond[5] = 7.0;
    rows.insert(3, ("beyond".into(), beyond));
    let mut away = rows[1].1.clone();
    away[0] += std::f64::consts::PI;
    rows.insert(5, ("away".into(), away));
    let from = PlanOptions {
        from: Some(rows.clone()),
        ..options(6)
    };
    let p = plan(&cell, &from).unwrap();
    assert_eq!(p.tried, rows.len());
    assert_eq!(p.feasible, drawn.stations.len());
    let ids: Vec<&str> = p.refused.iter().map(|(id, _)| id.as_str()).collect();
    assert_eq!(ids, ["beyond", "away"]);
    assert_eq!(p.refused[0].1, "joint limits");
    // Every chosen station is the table's row of its id.
    for s in &p.stations {
        let id = s.row.as_deref().unwrap();
        let (_, q) = rows.iter().find(|(r, _)| r == id).unwrap();
        assert_eq!(&s.joints, q);
    }
    // The same candidates drawn or read give the same choice.
    let drawn_plan = plan(&cell, &options(6)).unwrap();
    assert!((p.log_det - drawn_plan.log_det).abs() < 1e-9);
    // Too few feasible rows: degenerate, naming the reasons.
    let few = PlanOptions {
        from: Some(rows[..5].to_vec()),
        ..options(6)
    };
    let e = plan(&cell, &few).unwrap_err();
    assert!(matches!(e, handeye::Error::Degenerate { .. }), "{e}");
    assert!(e.to_string().contains("joint limits"), "{e}");
    // A row with the wrong joint count: bad input naming it.
    let short = PlanOptions {
        from: Some(vec![("short".into(), vec![0.0; 5])]),
        ..options(6)
    };
    let e = plan(&cell, &short).unwrap_err();
    assert!(
        matches!(e, handeye::Error::Input(_)) && e.to_string().contains("short"),
        "{e}"
    );
}

#[test]
fn stations_stay_near_the_start_configuration() {
    let cell = plan_cell::cell(Setup::EyeInHand);
    let start = feasible_candidates(&cell, &options(6)).unwrap().stations[0]
        .joints
        .clone();
    let max = 40f64.to_radians();
    let near = PlanOptions {
        feasibility: Feasibility {
            near: Some(Near {
                joints: start.clone(),
                max_distance: max,
            }),
            ..Feasibility::default()
        },
        ..options(6)
    };
    let p = plan(&cell, &near).unwrap();
    assert_eq!(p.stations.len(), 6);
    for s in &p.stations {
        for (q, q0) in s.joints.iter().zip(&start) {
            assert!((q - q0).abs() <= max + 1e-12, "{q} vs {q0}");
        }
    }
    // A start with the wrong joint count is refused naming the field.
    let wrong = PlanOptions {
        feasibility: Feasibility {
            near: Some(Near {
                joints: vec![0.0; 4],
                max_distance: max,
            }),
            ..Feasibility::default()
        },
        ..options(6)
    };
    let e = plan(&cell, &wrong).unwrap_err();
    let handeye::Error::Input(i) = e else {
        panic!("not an input error")
    };
    assert_eq!(i.item.as_deref(), Some("feasibility.near"));
}
