//! AX=XB sequences with known truth over the noise regimes of the robot and the camera, and the
//! comparison of the default workflow ([`calibrate_axxb`] with the nonlinear method) against the
//! closed forms and the solve with the true noise ([`solve_known_noise`] where the noise has the
//! model's shapes, [`solve_known_errors`] with the first-order pose errors otherwise), on the
//! same draws (`examples/axxb_regimes.rs` prints the table; `tests/axxb_weights.rs` asserts the
//! ratios on a subset).
//!
//! **Cell.** A UR5e ([`crate::robot::models::ur5e`]) around `q₀ = (0, −90°, 90°, −90°, −90°, 0)`,
//! every joint offset by a uniform draw within ± [`Regime::spread_deg`] (the base joints by a
//! third of it). Eye-in-hand: X = flange_from_camera (a seeded tilt up to 10°, offsets of about
//! 40 mm), the target 500 mm in front of the camera at `q₀`. Eye-to-hand: X = base_from_camera
//! 600 mm in front of a target on the flange (Y = flange_from_target).
//!
//! **Robot noise** ([`RobotNoise`]): a pose error `F̂ = F·exp(ε)` (flange frame), joint-angle
//! noise through the DH model (`F = FK(q + δ)`, `F̂ = FK(q)`), or DH errors fixed per draw
//! (`F = FK'(q)` with every `a`, `d`, `α` and joint offset perturbed, `F̂ = FK(q)`).
//! **Camera noise** ([`CameraNoise`]): the target turned about its own origin by `ω` and moved
//! in the camera frame by `v`, `Ĉ = (I, v)·C·(exp(ω), 0)`, with the depth (camera z) error
//! `depth_factor` times the lateral one (1: isotropic; 5–10: like a board pose from PnP).

use nalgebra::{Matrix6, Rotation3, Vector3, Vector6};

use crate::error::Error;
use crate::geometry::{Se3, compare as compare_transforms, so3};
use crate::io::LengthUnit;
use crate::motion::nonlinear::{block, solve_known_errors, solve_known_noise};
use crate::motion::{
    AxxbMethod, AxxbOptions, CalibrateOptions, PosePair, PoseSet, Selection, Setup, calibrate_axxb,
    solve_axxb_unchecked,
};
use crate::robot::models::ur5e;
use crate::robot::{KinematicAccuracy, KinematicModel};
use crate::sim::noise::Gaussian;
use crate::uncertainty::PoseErrors;

/// The robot's error (lengths mm, angles degrees, standard deviations per coordinate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobotNoise {
    /// A Gaussian pose error of the reported flange pose, in the flange frame.
    Pose {
        /// Rotation σ, degrees.
        rotation_deg: f64,
        /// Translation σ, mm.
        translation_mm: f64,
    },
    /// Joint-angle noise, degrees per joint, through the DH model.
    Joints {
        /// σ per joint, degrees.
        sigma_deg: f64,
    },
    /// DH parameter errors, drawn once per sequence.
    Dh {
        /// σ of every `a` and `d`, mm.
        length_mm: f64,
        /// σ of every `α` and joint offset, degrees.
        angle_deg: f64,
    },
}

/// The camera's board-pose error (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraNoise {
    /// Rotation σ of the target about its origin, degrees.
    pub rotation_deg: f64,
    /// Lateral (camera x, y) translation σ, mm.
    pub lateral_mm: f64,
    /// The depth (camera z) σ over the lateral one.
    pub depth_factor: f64,
}

/// One regime: the noise, the number of pairs, the spread of the stations and the setup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regime {
    /// The robot's error.
    pub robot: RobotNoise,
    /// The camera's error.
    pub camera: CameraNoise,
    /// Pose pairs per sequence.
    pub pairs: usize,
    /// Joint offsets from `q₀` within ± this, degrees (base joints a third of it).
    pub spread_deg: f64,
    /// Eye-in-hand or eye-to-hand.
    pub setup: Setup,
}

/// A drawn sequence and its truth.
#[derive(Debug, Clone)]
pub struct Draw {
    /// The noisy pose pairs.
    pub set: PoseSet,
    /// The true X.
    pub x: Se3,
    /// The commanded joint angles of each pair, rad.
    pub joints: Vec<Vec<f64>>,
}

const Q0_DEG: [f64; 6] = [0.0, -90.0, 90.0, -90.0, -90.0, 0.0];

impl Regime {
    /// A short label: robot noise, camera noise, pairs, spread, setup.
    pub fn label(&self) -> String {
        let robot = match self.robot {
            RobotNoise::Pose {
                rotation_deg,
                translation_mm,
            } => format!("pose {rotation_deg}°/{translation_mm}mm"),
            RobotNoise::Joints { sigma_deg } => format!("joints {sigma_deg}°"),
            RobotNoise::Dh { length_mm, angle_deg } => format!("DH {angle_deg}°/{length_mm}mm"),
        };
        let c = &self.camera;
        let camera = if c.depth_factor == 1.0 {
            format!("iso {}°/{}mm", c.rotation_deg, c.lateral_mm)
        } else {
            format!("pnp {}°/{}mm×{}", c.rotation_deg, c.lateral_mm, c.depth_factor)
        };
        let setup = match self.setup {
            Setup::EyeInHand => "in-hand",
            Setup::EyeToHand => "to-hand",
        };
        format!("{robot}, {camera}, n={}, ±{}°, {setup}", self.pairs, self.spread_deg)
    }

    /// The variances of the station noise components of [`crate::motion::nonlinear::solve_known_noise`]
    /// (target rotation, flange rotation, translation, depth; rad², mm²) that this regime's noise
    /// has exactly; `None` for joint-angle and DH errors, which have other shapes.
    pub fn true_noise(&self) -> Option<[f64; 4]> {
        let RobotNoise::Pose {
            rotation_deg,
            translation_mm,
        } = self.robot
        else {
            return None;
        };
        let c = &self.camera;
        Some([
            c.rotation_deg.to_radians().powi(2),
            rotation_deg.to_radians().powi(2),
            translation_mm.powi(2) + c.lateral_mm.powi(2),
            (c.depth_factor.powi(2) - 1.0) * c.lateral_mm.powi(2),
        ])
    }

    /// The sequence of `seed`.
    pub fn draw(&self, seed: u64) -> Result<Draw, Error> {
        let mut g = Gaussian::new(seed);
        let nominal = ur5e();
        let truth_model = match self.robot {
            RobotNoise::Dh { length_mm, angle_deg } => perturbed(&nominal, &mut g, length_mm, angle_deg),
            _ => nominal.clone(),
        };
        let q0: Vec<f64> = Q0_DEG.iter().map(|d| d.to_radians()).collect();
        let f0 = nominal.forward(&q0)?.se3().to_owned();
        let (x, y) = self.cell(&mut g, &f0);
        let mut pairs = Vec::with_capacity(self.pairs);
        let mut joints = Vec::with_capacity(self.pairs);
        for i in 0..self.pairs {
            let q: Vec<f64> = q0
                .iter()
                .enumerate()
                .map(|(j, q)| {
                    let s = if j < 3 { self.spread_deg / 3.0 } else { self.spread_deg };
                    q + g.uniform(-s, s).to_radians()
                })
                .collect();
            let (flange, reported) = self.robot_poses(&nominal, &truth_model, &q, &mut g)?;
            let camera = match self.setup {
                Setup::EyeInHand => x.inverse() * flange.inverse() * y,
                Setup::EyeToHand => x.inverse() * flange * y,
            };
            let c = &self.camera;
            let v = Vector3::new(g.normal(), g.normal(), c.depth_factor * g.normal()) * c.lateral_mm;
            let w = g.vec3(c.rotation_deg.to_radians());
            let noisy = Se3::new(Rotation3::identity(), v) * camera * Se3::new(so3::exp(&w), Vector3::zeros());
            pairs.push(PosePair::new(format!("p{i:02}"), reported, noisy));
            joints.push(q);
        }
        Ok(Draw {
            set: PoseSet::new(self.setup, LengthUnit::Millimetre, pairs)?,
            x,
            joints,
        })
    }

    /// `draw`'s set with its true pose errors to first order ([`PoseSet::robot_errors`],
    /// [`PoseSet::camera_errors`]). The robot's: for a flange pose error `F̂ = F·exp(ε)`,
    /// `Ad_F̂·Cov(ε)·Ad_F̂ᵀ` (left, base frame); for joint-angle and DH errors, the UR5e model's
    /// sensitivities ([`KinematicModel::pose_errors`]; the DH errors shared by all pairs). The
    /// camera's: `Ad_C·diag(σ_ω²·I, 0)·Ad_Cᵀ + diag(0, σ², σ², (f·σ)²)` (left, camera frame; `f`
    /// the depth factor), independent between pairs.
    pub fn with_true_errors(&self, draw: &Draw) -> Result<PoseSet, Error> {
        let robot = self.robot_errors(draw)?;
        let c = &self.camera;
        let lateral = c.lateral_mm.powi(2);
        let position = Matrix6::from_diagonal(&Vector6::new(
            0.0,
            0.0,
            0.0,
            lateral,
            lateral,
            c.depth_factor.powi(2) * lateral,
        ));
        let turn = block(c.rotation_deg.to_radians().powi(2), 0.0);
        let camera = PoseErrors::uncorrelated(draw.set.pairs.iter().map(|p| {
            let ad = p.camera_from_target.adjoint();
            ad * turn * ad.transpose() + position
        }));
        Ok(draw.set.clone().with_robot_errors(robot)?.with_camera_errors(camera)?)
    }

    /// The robot's part of [`Regime::with_true_errors`].
    fn robot_errors(&self, draw: &Draw) -> Result<PoseErrors, Error> {
        let accuracy = match self.robot {
            RobotNoise::Pose {
                rotation_deg,
                translation_mm,
            } => {
                let own = block(rotation_deg.to_radians().powi(2), translation_mm.powi(2));
                return Ok(PoseErrors::uncorrelated(draw.set.pairs.iter().map(|p| {
                    let ad = p.base_from_flange.adjoint();
                    ad * own * ad.transpose()
                })));
            }
            RobotNoise::Joints { sigma_deg } => KinematicAccuracy {
                length_sigma_mm: 0.0,
                angle_sigma: 0.0,
                joint_sigma: sigma_deg.to_radians(),
            },
            RobotNoise::Dh { length_mm, angle_deg } => KinematicAccuracy {
                length_sigma_mm: length_mm,
                angle_sigma: angle_deg.to_radians(),
                joint_sigma: 0.0,
            },
        };
        Ok(ur5e().pose_errors(&draw.joints, &accuracy)?)
    }

    /// The true X and Y of a draw, from the flange pose at `q₀`.
    fn cell(&self, g: &mut Gaussian, f0: &Se3) -> (Se3, Se3) {
        let tilt = g.vec3(1.0).normalize() * g.uniform(0.0, 10f64.to_radians());
        let facing = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        match self.setup {
            Setup::EyeInHand => {
                let offset = g.vec3(40.0) + Vector3::new(0.0, 0.0, 60.0);
                let x = Se3::new(so3::exp(&tilt), offset);
                let y = *f0 * x * Se3::new(facing, Vector3::new(0.0, 0.0, 500.0));
                (x, y)
            }
            Setup::EyeToHand => {
                let y = Se3::new(so3::exp(&tilt), g.vec3(30.0) + Vector3::new(0.0, 0.0, 40.0));
                let x = *f0 * y * Se3::new(facing, Vector3::new(0.0, 0.0, 600.0));
                (x, y)
            }
        }
    }

    /// The true and the reported base_from_flange at the commanded joints `q`.
    fn robot_poses(
        &self,
        nominal: &KinematicModel,
        truth_model: &KinematicModel,
        q: &[f64],
        g: &mut Gaussian,
    ) -> Result<(Se3, Se3), Error> {
        let commanded = *nominal.forward(q)?.se3();
        Ok(match self.robot {
            RobotNoise::Pose {
                rotation_deg,
                translation_mm,
            } => {
                let e = Vector6::from_iterator(
                    g.vec3(rotation_deg.to_radians())
                        .iter()
                        .chain(g.vec3(translation_mm).iter())
                        .copied(),
                );
                (commanded, commanded * Se3::exp(&e))
            }
            RobotNoise::Joints { sigma_deg } => {
                let actual: Vec<f64> = q.iter().map(|v| v + g.normal() * sigma_deg.to_radians()).collect();
                (*nominal.forward(&actual)?.se3(), commanded)
            }
            RobotNoise::Dh { .. } => (*truth_model.forward(q)?.se3(), commanded),
        })
    }
}

/// `model` with every `a`, `d` (σ `length_mm`), `α` and joint offset (σ `angle_deg`) perturbed.
fn perturbed(model: &KinematicModel, g: &mut Gaussian, length_mm: f64, angle_deg: f64) -> KinematicModel {
    let mut m = model.clone();
    for j in &mut m.joints {
        j.a += g.normal() * length_mm;
        j.d += g.normal() * length_mm;
        j.alpha += (g.normal() * angle_deg).to_radians();
        j.offset += (g.normal() * angle_deg).to_radians();
    }
    m
}

/// Mean errors of one method over the draws of a regime.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodErrors {
    /// The method's name (`default` for the workflow).
    pub method: String,
    /// Mean rotation error, degrees.
    pub rotation_deg: f64,
    /// Mean translation error, mm.
    pub translation_mm: f64,
}

/// The comparison over one regime's draws.
#[derive(Debug, Clone, PartialEq)]
pub struct RegimeSummary {
    /// The regime.
    pub regime: Regime,
    /// Draws every method answered (the means are over these).
    pub draws: usize,
    /// Draws the default workflow refused (degenerate motion), or that a closed form or the
    /// known-noise solve could not solve.
    pub skipped: usize,
    /// Draws whose default result failed its own consistency test (returned flagged here).
    pub inconsistent: usize,
    /// The default workflow's errors.
    pub default: MethodErrors,
    /// Each closed form's errors.
    pub closed_forms: Vec<MethodErrors>,
    /// The weighted solve with the draw's true noise on the same draws ([`Regime::true_noise`]
    /// where it has the noise model's shapes, [`Regime::with_true_errors`] otherwise): a bound
    /// no estimator of the noise can beat by much.
    pub oracle: MethodErrors,
    /// The same with the pairs' pose errors taken as independent (their correlation through
    /// the DH errors dropped; the oracle itself elsewhere): what a weighting that sees only the
    /// pose pairs could at best reach.
    pub oracle_independent: MethodErrors,
    /// Joint-angle and DH regimes: the default workflow with the robot's pose errors stated
    /// (from the model's accuracy at each pair's joints).
    pub stated: Option<MethodErrors>,
}

impl RegimeSummary {
    /// The default's mean error over the best closed form's, in rotation and in translation
    /// (each component's best taken separately).
    pub fn ratio_to_best(&self) -> (f64, f64) {
        let best_r = self
            .closed_forms
            .iter()
            .map(|m| m.rotation_deg)
            .fold(f64::INFINITY, f64::min);
        let best_t = self
            .closed_forms
            .iter()
            .map(|m| m.translation_mm)
            .fold(f64::INFINITY, f64::min);
        (self.default.rotation_deg / best_r, self.default.translation_mm / best_t)
    }

    /// The default's mean error over Park's, in rotation and in translation.
    pub fn ratio_to_park(&self) -> Option<(f64, f64)> {
        self.over_park(&self.default)
    }

    /// The known-noise solve's mean error over Park's.
    pub fn oracle_ratio_to_park(&self) -> Option<(f64, f64)> {
        self.over_park(&self.oracle)
    }

    /// The independent-pairs known-noise solve's mean error over Park's.
    pub fn independent_ratio_to_park(&self) -> Option<(f64, f64)> {
        self.over_park(&self.oracle_independent)
    }

    /// The default's with the robot's accuracy stated, over Park's (the default's where the
    /// regime has no stated form).
    pub fn stated_ratio_to_park(&self) -> Option<(f64, f64)> {
        self.over_park(self.stated.as_ref().unwrap_or(&self.default))
    }

    /// `errors` over Park's, in rotation and in translation.
    fn over_park(&self, errors: &MethodErrors) -> Option<(f64, f64)> {
        let park = self.closed_forms.iter().find(|m| m.method == AxxbMethod::Park.name())?;
        Some((
            errors.rotation_deg / park.rotation_deg,
            errors.translation_mm / park.translation_mm,
        ))
    }
}

/// The closed forms compared.
pub const CLOSED_FORMS: [AxxbMethod; 5] = [
    AxxbMethod::Tsai,
    AxxbMethod::Park,
    AxxbMethod::Horaud,
    AxxbMethod::Andreff,
    AxxbMethod::Daniilidis,
];

/// The default workflow and every closed form on `draws` sequences of `regime` (seeds
/// `first_seed…`).
pub fn compare(regime: &Regime, draws: usize, first_seed: u64) -> Result<RegimeSummary, Error> {
    let mut sums = vec![(0.0, 0.0); CLOSED_FORMS.len() + 1];
    let (mut oracle, mut independent, mut stated) = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0));
    let (mut used, mut skipped, mut inconsistent) = (0, 0, 0);
    let options = CalibrateOptions {
        accept_inconsistent: true,
        ..CalibrateOptions::default()
    };
    for k in 0..draws as u64 {
        let d = regime.draw(first_seed + k)?;
        let Ok(cal) = calibrate_axxb(&d.set, Selection::One(AxxbMethod::Nonlinear), &options, None) else {
            skipped += 1;
            continue;
        };
        let forms: Result<Vec<Se3>, Error> = CLOSED_FORMS
            .iter()
            .map(|m| solve_axxb_unchecked(&d.set, *m, &AxxbOptions::default()).map(|s| s.x))
            .collect();
        let Ok(forms) = forms else {
            skipped += 1;
            continue;
        };
        let Ok(refs) = references(regime, &d, &options) else {
            skipped += 1;
            continue;
        };
        add_error(&mut oracle, &refs.oracle, &d.x);
        add_error(&mut independent, &refs.independent, &d.x);
        if let Some(x) = &refs.stated {
            add_error(&mut stated, x, &d.x);
        }
        inconsistent += usize::from(!cal.consistent());
        used += 1;
        for (sum, x) in sums.iter_mut().zip(std::iter::once(&cal.solution.x).chain(&forms)) {
            add_error(sum, x, &d.x);
        }
    }
    if used == 0 {
        return Err(Error::degenerate(
            "the regime's comparison",
            format!(
                "none of the {draws} draws of `{}` could be solved by every method",
                regime.label()
            ),
        ));
    }
    let n = used as f64;
    let errors = |name: &str, s: (f64, f64)| MethodErrors {
        method: name.to_string(),
        rotation_deg: s.0 / n,
        translation_mm: s.1 / n,
    };
    Ok(RegimeSummary {
        regime: *regime,
        draws: used,
        skipped,
        inconsistent,
        default: errors("default", sums[0]),
        closed_forms: CLOSED_FORMS
            .iter()
            .zip(&sums[1..])
            .map(|(m, s)| errors(m.name(), *s))
            .collect(),
        oracle: errors("known noise", oracle),
        oracle_independent: errors("known noise, pairs independent", independent),
        stated: regime
            .true_noise()
            .is_none()
            .then(|| errors("default, robot accuracy stated", stated)),
    })
}

/// The solves of a draw that know more than the pose pairs, each started at the truth with Y
/// implied by it.
struct References {
    /// The weighted solve with the draw's true noise: [`solve_known_noise`] for flange pose
    /// errors, [`solve_known_errors`] with [`Regime::with_true_errors`] for the others.
    oracle: Se3,
    /// The same with the pairs' errors taken as independent ([`PoseErrors::independent`]);
    /// the oracle itself except with DH errors, the only ones shared by the pairs.
    independent: Se3,
    /// Joint-angle and DH errors: the default workflow with the robot's true pose errors stated
    /// ([`PoseSet::robot_errors`], as a pairs file with `joints` and `robot_accuracy` gives
    /// them), the camera's estimated.
    stated: Option<Se3>,
}

fn references(regime: &Regime, d: &Draw, options: &CalibrateOptions) -> Result<References, Error> {
    let y = d.set.consistency(&d.x)?.y;
    if let Some(theta) = regime.true_noise() {
        let oracle = solve_known_noise(&d.set, d.x, y, theta)?;
        return Ok(References {
            oracle,
            independent: oracle,
            stated: None,
        });
    }
    let mut set = regime.with_true_errors(d)?;
    let oracle = solve_known_errors(&set, d.x, y)?;
    let independent = match (&regime.robot, &set.robot_errors) {
        (RobotNoise::Dh { .. }, Some(errors)) => {
            solve_known_errors(&set.clone().with_robot_errors(errors.independent())?, d.x, y)?
        }
        _ => oracle,
    };
    set.camera_errors = None;
    let stated = calibrate_axxb(&set, Selection::One(AxxbMethod::Nonlinear), options, None)?;
    Ok(References {
        oracle,
        independent,
        stated: Some(stated.solution.x),
    })
}

/// Add the rotation (°) and translation (mm) error of `x` against `truth` to `sum`.
fn add_error(sum: &mut (f64, f64), x: &Se3, truth: &Se3) {
    let c = compare_transforms(truth, x);
    sum.0 += c.rotation_deg;
    sum.1 += c.translation_norm;
}

/// The benchmark's grid: every robot noise at the low and high end of its range × isotropic
/// camera noise (low, high) and PnP-like noise × 5, 10, 20, 40 pairs × small (±10°) and large
/// (±45°) station spreads; eye-in-hand where the sum of the four choices' indices is even,
/// eye-to-hand where it is odd.
pub fn grid() -> Vec<Regime> {
    let robots = [
        RobotNoise::Pose {
            rotation_deg: 0.01,
            translation_mm: 0.1,
        },
        RobotNoise::Pose {
            rotation_deg: 0.05,
            translation_mm: 0.5,
        },
        RobotNoise::Joints { sigma_deg: 0.002 },
        RobotNoise::Joints { sigma_deg: 0.01 },
        RobotNoise::Dh {
            length_mm: 0.1,
            angle_deg: 0.01,
        },
        RobotNoise::Dh {
            length_mm: 0.5,
            angle_deg: 0.05,
        },
    ];
    let cameras = [
        CameraNoise {
            rotation_deg: 0.01,
            lateral_mm: 0.3,
            depth_factor: 1.0,
        },
        CameraNoise {
            rotation_deg: 0.3,
            lateral_mm: 6.0,
            depth_factor: 1.0,
        },
        CameraNoise {
            rotation_deg: 0.05,
            lateral_mm: 0.2,
            depth_factor: 8.0,
        },
    ];
    let mut out = Vec::new();
    for (a, robot) in robots.into_iter().enumerate() {
        for (b, camera) in cameras.into_iter().enumerate() {
            for (c, pairs) in [5, 10, 20, 40].into_iter().enumerate() {
                for (d, spread_deg) in [10.0, 45.0].into_iter().enumerate() {
                    let setup = if (a + b + c + d) % 2 == 0 {
                        Setup::EyeInHand
                    } else {
                        Setup::EyeToHand
                    };
                    out.push(Regime {
                        robot,
                        camera,
                        pairs,
                        spread_deg,
                        setup,
                    });
                }
            }
        }
    }
    out
}

/// The geometric mean of the default's error over Park's across `summaries`, rotation and
/// translation.
pub fn geometric_mean_ratio_to_park(summaries: &[RegimeSummary]) -> (f64, f64) {
    geometric_mean_of(summaries, RegimeSummary::ratio_to_park)
}

/// The geometric mean of `ratio` (one of [`RegimeSummary`]'s ratios to Park's) across
/// `summaries`.
pub fn geometric_mean_of(summaries: &[RegimeSummary], ratio: fn(&RegimeSummary) -> Option<(f64, f64)>) -> (f64, f64) {
    geometric_mean(summaries.iter().filter_map(ratio).collect())
}

fn geometric_mean(ratios: Vec<(f64, f64)>) -> (f64, f64) {
    let n = ratios.len().max(1) as f64;
    let (lr, lt) = ratios
        .iter()
        .fold((0.0, 0.0), |(a, b), (r, t)| (a + r.ln(), b + t.ln()));
    ((lr / n).exp(), (lt / n).exp())
}
