//! The walk as a stream: the rapier3d world stepped one physics step at a time, its poses
//! smoothed and differentiated on the fly into truth samples, so that memory stays flat in the
//! walk's length. [`simulate`] collects this stream; the GaitSim FMU pulls from it sample by
//! sample. The arithmetic is the batch form's (`smooth`, `differentiate` in `post.rs`, kept for the tests), operation for
//! operation, so both give the same bits.

use std::collections::VecDeque;

use rapier3d::prelude::{ColliderHandle, RigidBodyHandle};

use super::multirate::{Knot, Knots, Released, Schedule};
use super::*;

/// A pose of the IMU: position (NED, m), attitude, contact, foot flat.
type Pose = (Vector3<f64>, UnitQuaternion<f64>, bool, bool);

/// Smoothing passes of the binomial filter (`smooth`).
const PASSES: usize = 4;

/// A placeholder pose for the slots not yet filled.
const NO_POSE: Pose = (
    Vector3::new(0.0, 0.0, 0.0),
    UnitQuaternion::new_unchecked(Quaternion::new(1.0, 0.0, 0.0, 0.0)),
    false,
    false,
);

/// One streaming pass of the binomial filter [1, 2, 1]/4: `smooth` on a stream. The first
/// and the last pose pass unchanged, as in the batch form.
#[derive(Debug, Clone)]
struct Binomial {
    /// The last two inputs, older first (valid from `held[2 - n]` on).
    held: [Pose; 2],
    /// Inputs held: 0, 1 or 2.
    n: u8,
}

impl Default for Binomial {
    fn default() -> Self {
        Self {
            held: [NO_POSE; 2],
            n: 0,
        }
    }
}

impl Binomial {
    /// Feed the next pose; the output it completes, if any.
    fn push(&mut self, x: Pose) -> Option<Pose> {
        let out = match self.n {
            0 => Some(x),
            1 => None,
            _ => Some(smooth_one(&self.held[0], &self.held[1], &x)),
        };
        self.held = [self.held[1], x];
        self.n = (self.n + 1).min(2);
        out
    }

    /// The end of the stream: the last pose, unchanged (none if it was also the first).
    fn finish(&mut self) -> Option<Pose> {
        let out = (self.n == 2).then_some(self.held[1]);
        self.n = 0;
        out
    }
}

/// Central differences on a stream of smoothed poses: `differentiate` on a stream.
#[derive(Debug, Clone)]
struct Differentiator {
    /// The last two poses, older first.
    held: [Pose; 2],
    /// Poses received.
    n: usize,
}

impl Default for Differentiator {
    fn default() -> Self {
        Self {
            held: [NO_POSE; 2],
            n: 0,
        }
    }
}

impl Differentiator {
    fn push(&mut self, x: Pose, dt: f64, g: &Vector3<f64>) -> Option<TruthSample> {
        let out =
            (self.n >= 2).then(|| truth_of(&self.held[0], &self.held[1], &x, self.n - 1, dt, g));
        self.held = [self.held[1], x];
        self.n += 1;
        out
    }
}

/// The simulated walk, one truth sample at a time.
pub struct WalkStream {
    world: PhysicsWorld,
    pub(super) reference: Reference,
    ground: ColliderHandle,
    shoe: RigidBodyHandle,
    pad: RigidBodyHandle,
    toe_pad: RigidBodyHandle,
    toe: ColliderHandle,
    pad_col: ColliderHandle,
    inertia: Matrix3<f64>,
    m_tot: f64,
    kp: f64,
    kd: f64,
    lever: Vector3<f64>,
    gvec: Vector3<f64>,
    dt: f64,
    step: usize,
    n_steps: usize,
    passes: [Binomial; PASSES],
    diff: Differentiator,
    finished: bool,
    ready: VecDeque<TruthSample>,
    /// Fine or coarse steps (multi-rate physics).
    schedule: Schedule,
    /// World states waiting for the next one, to interpolate between them.
    knots: Knots,
    /// The fine steps the last knot released (a buffer kept between steps).
    released: Released,
    /// The contact at the last step.
    last_contact: bool,
    /// Fine steps after a contact begins ([`GaitParams::heel_strike_window_s`]`[1]`) and
    /// after it ends ([`GaitParams::toe_off_window_s`]`[1]`) (s).
    after_contact_s: [f64; 2],
    /// Fine steps in the last physics step.
    last_k: usize,
    /// The sensor's attitude on the shoe, if tilted ([`GaitParams::mount_rotation`]).
    mount: Option<UnitQuaternion<f64>>,
    /// Linear and angular velocity (m/s, rad/s, world frame) of the shoe, the heel pad and
    /// the toe pad at the start of the last physics step, once there was one.
    prev_vel: Option<[(Vector3<f64>, Vector3<f64>); 3]>,
}

/// Step of the reference's central differences (s).
const H: f64 = 2e-4;

/// Half the length and width of the block under a footprint off the start's floor (m): the
/// shoe's pads (±0.12 m) stand on it, and it ends before a stair stride's previous footprint.
const BLOCK_HALF_M: [f64; 2] = [0.2, 0.2];

/// The ground: the floor, and a block under each footprint off it (a stair step), as one
/// collider, so that the contacts are found as on a flat floor.
fn ground_collider(footprints: &[Footprint]) -> ColliderBuilder {
    let floor = ColliderBuilder::cuboid(500.0, 500.0, 0.5);
    let raised: Vec<&Footprint> = footprints.iter().filter(|f| f.d_m < 0.0).collect();
    if raised.is_empty() {
        return floor;
    }
    let mut shapes = vec![(
        rapier3d::math::Pose::IDENTITY,
        rapier3d::geometry::SharedShape::cuboid(500.0, 500.0, 0.5),
    )];
    for f in raised {
        let h = -f.d_m;
        // No longer than half the way to a footprint at another height: a foot on the step
        // below stands clear of this one's block (a stride of one tread is 0.29 m).
        let nearest = footprints
            .iter()
            .filter(|g| g.d_m != f.d_m)
            .map(|g| (g.n_m - f.n_m).phypot(g.e_m - f.e_m))
            .fold(f64::INFINITY, f64::min);
        let half_len = BLOCK_HALF_M[0].min(0.5 * nearest);
        // In the ground body's frame, whose origin is 0.5 m below the floor.
        let at = rapier3d::math::Vector::new(f.n_m, f.e_m, -0.5 - h / 2.0);
        let q = UnitQuaternion::new_unchecked(zupt_core::math::quat_exp(&Vector3::new(
            0.0, 0.0, f.yaw_rad,
        )));
        let rot = rapier3d::math::Rotation::from_xyzw(q.i, q.j, q.k, q.w);
        shapes.push((
            rapier3d::math::Pose::from_parts(at, rot),
            rapier3d::geometry::SharedShape::cuboid(half_len, BLOCK_HALF_M[1], h / 2.0),
        ));
    }
    ColliderBuilder::compound(shapes)
}

impl WalkStream {
    /// The world of the walk over `footprints`, before its first step.
    ///
    /// # Errors
    /// [`Error::Config`] for invalid parameters, fewer than two footprints or a walk longer
    /// than [`MAX_WALK_S`].
    pub fn new(footprints: &[Footprint], p: &GaitParams, seed: u64) -> Result<WalkStream> {
        p.validate()?;
        if footprints.len() < 2 {
            return Err(Error::Config {
                field: "footprints".into(),
                message: "need at least two".into(),
            });
        }
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let reference = Reference::new(footprints.to_vec(), *p, &mut rng);
        let dt = 1.0 / p.physics_rate_hz;

        let mut world = PhysicsWorld {
            gravity: rapier3d::math::Vector::new(0.0, 0.0, GRAVITY),
            ..Default::default()
        };
        world.integration_parameters.dt = dt;
        world.integration_parameters.num_solver_iterations = p.solver_iterations;
        // No continuous collision detection: at the physics rate a contact ball (12 mm) would
        // have to move faster than 96 m/s at 8 kHz to cross its radius in one step, and the
        // swing of a fast run peaks near 10 m/s. Without it the walks are the same bits
        // (`cmp` of five walks, running at 4 m/s and harshness 1 among them) and the simulator
        // about 2 % faster.
        world.integration_parameters.max_ccd_substeps = 0;
        let (_g, ground) = world.insert(
            RigidBodyBuilder::fixed().translation(rapier3d::math::Vector::new(0.0, 0.0, 0.5)),
            ground_collider(footprints).friction(1.0),
        );
        let (p0, r0, _) = reference.pose(0.0);
        let q0 = UnitQuaternion::from_rotation_matrix(&r0);
        let rot0 = rapier3d::math::Rotation::from_xyzw(q0.i, q0.j, q0.k, q0.w);
        let shoe_body = RigidBodyBuilder::dynamic()
            .pose(rapier3d::math::Pose::from_parts(v3(&p0), rot0))
            .can_sleep(false)
            .build();
        let (shoe, _) = world.insert(
            shoe_body,
            // The box gives the shoe its mass and inertia; the ground touches only the toe pad
            // and the heel pad. (A box colliding with the ground hit it with its front-bottom
            // edge at about 37° of toe-down pitch, 8 mm ahead of the toe ball: a 28 g one-step
            // spike in the middle of every heel off, whatever the harshness.)
            ColliderBuilder::cuboid(SHOE_HALF[0], SHOE_HALF[1], SHOE_HALF[2])
                .mass(p.shoe_mass_kg)
                .collision_groups(InteractionGroups::none()),
        );
        // Two pads, heel and toe, each a ball on a prismatic joint whose force-based motor is
        // the sole's spring and damper. (A rigid toe ball slapped the ground at the end of a
        // running stride's short loading: 58 g at 4 m/s, 104 g landing flat-footed.)
        let wn = std::f64::consts::TAU * p.pad_hz();
        let k = p.shoe_mass_kg * wn * wn;
        let c = 2.0 * p.pad_damping_ratio * p.shoe_mass_kg * wn;
        let mut pad_at = |x: f64| {
            let at = Vector3::new(x, 0.0, SHOE_HALF[2]);
            let pos = p0 + r0 * at;
            let body = RigidBodyBuilder::dynamic()
                .pose(rapier3d::math::Pose::from_parts(v3(&pos), rot0))
                .can_sleep(false)
                .build();
            let (pad, col) = world.insert(
                body,
                ColliderBuilder::ball(CONTACT_RADIUS)
                    .mass(PAD_MASS)
                    .friction(1.0),
            );
            let joint = PrismaticJointBuilder::new(rapier3d::math::Vector::Z)
                .local_anchor1(v3(&at))
                .local_anchor2(rapier3d::math::Vector::ZERO)
                .limits([-PAD_TRAVEL, 0.0])
                .motor_model(MotorModel::ForceBased)
                .motor_position(0.0, k, c)
                .contacts_enabled(false);
            world.insert_impulse_joint(shoe, pad, joint);
            (pad, col)
        };
        let (pad, pad_col) = pad_at(-CONTACT_X);
        let (toe_pad, toe) = pad_at(CONTACT_X);

        let inertia = {
            let b = &world.bodies[shoe];
            let mp = b.mass_properties().local_mprops;
            let pi = mp.principal_inertia();
            let f = mp.principal_inertia_local_frame;
            let fr = nq(&f).to_rotation_matrix().into_inner();
            fr * Matrix3::from_diagonal(&Vector3::new(pi.x, pi.y, pi.z)) * fr.transpose()
        };
        let wc = std::f64::consts::TAU * p.control_bandwidth_hz;
        let duration = reference.duration();
        if duration.is_nan() || duration > MAX_WALK_S {
            return Err(Error::Config {
                field: "footprints".into(),
                message: format!(
                    "the walk would last {duration:.0} s, more than {MAX_WALK_S} s; use fewer strides or shorter pauses"
                ),
            });
        }
        let n_steps = (duration / dt).floor() as usize;
        let schedule = Schedule::new(&reference, p);
        Ok(WalkStream {
            world,
            reference,
            ground,
            shoe,
            pad,
            toe_pad,
            toe,
            pad_col,
            inertia,
            m_tot: p.shoe_mass_kg + 2.0 * PAD_MASS,
            kp: wc * wc,
            kd: 2.0 * wc,
            lever: Vector3::from(p.lever_arm_m),
            gvec: Vector3::new(0.0, 0.0, GRAVITY),
            dt,
            step: 0,
            n_steps,
            passes: Default::default(),
            diff: Differentiator::default(),
            finished: false,
            ready: VecDeque::new(),
            schedule,
            knots: Knots::default(),
            released: Vec::new(),
            last_contact: true,
            after_contact_s: [p.heel_strike_window_s[1], p.toe_off_window_s[1]],
            last_k: 1,
            prev_vel: None,
            mount: p.mount_rotation(),
        })
    }

    /// Truth samples the walk will give (for a capacity).
    pub fn len_hint(&self) -> usize {
        self.n_steps.saturating_sub(1)
    }

    /// The physics rate (Hz).
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.dt
    }

    /// The next truth sample (the physics steps it needs are taken now); `None` at the end.
    ///
    /// # Errors
    /// [`Error::Simulation`] if the shoe leaves the reference by more than 0.2 m or the
    /// physics state becomes non-finite.
    pub fn next_truth(&mut self) -> Result<Option<TruthSample>> {
        loop {
            if let Some(x) = self.ready.pop_front() {
                return Ok(Some(x));
            }
            if self.step <= self.n_steps {
                let k = self
                    .schedule
                    .stride(self.step, self.n_steps, self.dt, self.last_k);
                let knot = self.physics_step(k)?;
                let mut released = std::mem::take(&mut self.released);
                self.knots.push(knot, &mut released);
                self.feed_released(&mut released);
                self.released = released;
            } else if !self.finished {
                self.finished = true;
                let mut released = std::mem::take(&mut self.released);
                self.knots.finish(&mut released);
                self.feed_released(&mut released);
                self.released = released;
                self.feed(None);
            } else {
                return Ok(None);
            }
        }
    }

    /// Pass the fine steps a knot released through the smoothing passes, as IMU poses.
    fn feed_released(&mut self, released: &mut Released) {
        for (j, ps, qs, contact) in released.drain(..) {
            let flat = self.reference.flat_at(j as f64 * self.dt);
            let q = self.mount.map_or(qs, |m| qs * m);
            self.feed(Some((ps + qs * self.lever, q, contact, flat)));
        }
    }

    /// Pass a pose (or, with `None`, the end of the stream) through the smoothing passes and
    /// the differentiator.
    fn feed(&mut self, pose: Option<Pose>) {
        let Some(x) = pose else {
            return self.finish_passes();
        };
        // A pose in makes at most one pose out of each pass: no buffer needed.
        let mut cur = x;
        for pass in &mut self.passes {
            match pass.push(cur) {
                Some(y) => cur = y,
                None => return,
            }
        }
        if let Some(t) = self.diff.push(cur, self.dt, &self.gvec) {
            self.ready.push_back(t);
        }
    }

    /// The end of the stream: each pass releases its held pose, which the later passes take
    /// as one more input (so the last pass may release several at once).
    fn finish_passes(&mut self) {
        let mut inputs: Vec<Pose> = Vec::new();
        for pass in &mut self.passes {
            let mut out = Vec::with_capacity(inputs.len() + 1);
            for x in inputs {
                out.extend(pass.push(x));
            }
            out.extend(pass.finish());
            inputs = out;
        }
        for x in inputs {
            if let Some(t) = self.diff.push(x, self.dt, &self.gvec) {
                self.ready.push_back(t);
            }
        }
    }

    /// Record the shoe's state at the current step, then drive the shoe toward the reference
    /// and step the world by `k` physics steps (1, or the coarse ratio).
    fn physics_step(&mut self, k: usize) -> Result<Knot> {
        let t = self.step as f64 * self.dt;
        let j = self.step;
        self.step += k;
        let world = &mut self.world;
        world.integration_parameters.dt = k as f64 * self.dt;
        // Rapier's step (symplectic Euler) takes v ← v + a h, then x ← x + h v: the velocity
        // a body holds at the start of a step stands for half a step before it. When h
        // changes, shift it by −½ a (h_new − h_old), a from the last two velocities, or the
        // first step at the new rate starts from a velocity half a step off: 5.8 mm/s at
        // 40 m/s² from 8 kHz to 1 kHz, a 33 m/s² spike in the truth's specific force (1.0 mm/s
        // left with the shift). One rate never changes h, so its bits are untouched.
        let bodies = [self.shoe, self.pad, self.toe_pad];
        let mut now = bodies.map(|h| {
            let b = &world.bodies[h];
            (n3(b.linvel()), n3(b.angvel()))
        });
        if let (Some(prev), true) = (self.prev_vel, k != self.last_k) {
            let c = -0.5 * (k as f64 - self.last_k as f64) / self.last_k as f64;
            for ((h, (v, w)), (v0, w0)) in bodies.iter().zip(now.iter_mut()).zip(prev) {
                *v += (*v - v0) * c;
                *w += (*w - w0) * c;
                let b = &mut world.bodies[*h];
                b.set_linvel(v3(v), true);
                b.set_angvel(v3(w), true);
            }
        }
        self.prev_vel = Some(now);
        self.last_k = k;
        let (ps, qs) = {
            let b = &world.bodies[self.shoe];
            (n3(b.translation()), nq(b.rotation()))
        };
        // Touching, not rapier's "active" contact: that one holds from the prediction distance
        // (2 cm) on, and made every contact 54–73 ms longer than the planned stance.
        let contact = [self.toe, self.pad_col].iter().any(|&cc| {
            world
                .narrow_phase
                .contact_pair(self.ground, cc)
                .and_then(|cp| cp.find_deepest_contact())
                .is_some_and(|(_, c)| c.dist <= TOUCH_DISTANCE_M)
        });
        if contact != self.last_contact {
            let after = self.after_contact_s[usize::from(!contact)];
            self.schedule.fine_until_s = self.schedule.fine_until_s.max(t + after);
            self.last_contact = contact;
        }
        let reference = &self.reference;
        let (pr, rr, _) = reference.pose(t);
        let knot = Knot { j, ps, qs, contact };
        if (ps - pr).norm() > 0.2 {
            return Err(Error::Simulation(format!(
                "shoe left the reference by {:.3} m at t = {t:.3} s",
                (ps - pr).norm()
            )));
        }
        // Reference derivatives by central differences.
        let (pm, rm, _) = reference.pose(t - H);
        let (pp, rp, _) = reference.pose(t + H);
        let v_ref = (pp - pm) / (2.0 * H);
        let a_ref = ((pp - 2.0 * pr + pm) / (H * H)).cap_magnitude(MAX_FEED_FORWARD_ACC_M_S2);
        let w_ref = rotvec(&(rp * rm.transpose())) / (2.0 * H);
        let w_m = rotvec(&(rr * rm.transpose())) / H;
        let w_p = rotvec(&(rp * rr.transpose())) / H;
        let al_ref = ((w_p - w_m) / H).cap_magnitude(MAX_FEED_FORWARD_ANG_ACC_RAD_S2);
        let (kp, kd, m_tot) = (self.kp, self.kd, self.m_tot);
        let b = &mut world.bodies[self.shoe];
        let (v, w) = (n3(b.linvel()), n3(b.angvel()));
        let f = (a_ref + (pr - ps) * kp + (v_ref - v) * kd) * m_tot - self.gvec * m_tot;
        let r = qs.to_rotation_matrix();
        let e_rot = rotvec(&(rr * r.inverse()));
        let i_w = r.matrix() * self.inertia * r.matrix().transpose();
        let tau = i_w * (al_ref + e_rot * kp + (w_ref - w) * kd) + w.cross(&(i_w * w));
        b.reset_forces(true);
        b.reset_torques(true);
        b.add_force(v3(&f), true);
        b.add_torque(v3(&tau), true);
        world.step();
        if !world.quarantine().bodies().is_empty() {
            let which: Vec<&str> = world
                .quarantine()
                .bodies()
                .iter()
                .map(|&hb| {
                    if hb == self.shoe {
                        "shoe"
                    } else if hb == self.pad {
                        "heel pad"
                    } else if hb == self.toe_pad {
                        "toe pad"
                    } else {
                        "?"
                    }
                })
                .collect();
            return Err(Error::Simulation(format!(
                "physics state became non-finite at t = {t:.4} s ({}); force {f:?}, torque {tau:?}",
                which.join(", ")
            )));
        }
        Ok(knot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poses(n: usize) -> Vec<Pose> {
        (0..n)
            .map(|k| {
                let x = k as f64;
                (
                    Vector3::new(x.sin(), x * x, 1.0 / (1.0 + x)),
                    UnitQuaternion::from_euler_angles(0.1 * x, (0.3 * x).cos(), -0.2 * x),
                    k % 3 == 0,
                    k % 2 == 0,
                )
            })
            .collect()
    }

    /// The streaming passes and differences give the batch form's bits for every length,
    /// the short ones (where the ends are most of the walk) included.
    #[test]
    fn streaming_equals_batch() {
        let g = Vector3::new(0.0, 0.0, GRAVITY);
        for n in 0..12 {
            let p = poses(n);
            let mut passes: [Binomial; PASSES] = Default::default();
            let mut diff = Differentiator::default();
            let mut got = Vec::new();
            let run =
                |x: Option<Pose>, passes: &mut [Binomial; PASSES], diff: &mut Differentiator| {
                    let mut inputs: Vec<Pose> = x.into_iter().collect();
                    for pass in passes.iter_mut() {
                        let mut out = Vec::new();
                        for y in inputs {
                            out.extend(pass.push(y));
                        }
                        if x.is_none() {
                            out.extend(pass.finish());
                        }
                        inputs = out;
                    }
                    inputs
                        .into_iter()
                        .filter_map(|y| diff.push(y, 1e-3, &g))
                        .collect::<Vec<_>>()
                };
            for x in &p {
                got.extend(run(Some(*x), &mut passes, &mut diff));
            }
            got.extend(run(None, &mut passes, &mut diff));
            let want = if n < 3 {
                Vec::new()
            } else {
                differentiate(&smooth(&smooth(&smooth(&smooth(&p)))), 1e-3, &g)
            };
            assert_eq!(got, want, "n = {n}");
        }
    }
}
