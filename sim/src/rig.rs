//! The rapier3d world of the rig: floor, start table and the tray.
//!
//! The tray is a dynamic cuboid of `RigParams::tray_mass`; the two hands act
//! on it only through forces at the handle points (and a wrist torque), added
//! every physics step; rapier integrates the motion and resolves the contact
//! with the table. Rapier works in `f32`; this module converts to `f64`
//! (nalgebra) at its boundary.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use crate::{RigParams, StartPose};

/// The kinematic state of the tray, world frame, `f64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrayState {
    /// Centre of mass position, m.
    pub position: Vector3<f64>,
    /// Orientation, body to world.
    pub orientation: UnitQuaternion<f64>,
    /// Linear velocity of the centre of mass, m/s.
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity, world frame, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl TrayState {
    /// World position of a point given in the tray frame.
    #[must_use]
    pub fn point(&self, local: Vector3<f64>) -> Vector3<f64> {
        self.position + self.orientation * local
    }

    /// World velocity of a point given in the tray frame.
    #[must_use]
    pub fn point_velocity(&self, local: Vector3<f64>) -> Vector3<f64> {
        self.linear_velocity + self.angular_velocity.cross(&(self.orientation * local))
    }

    /// `true` when every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.orientation.coords.iter().all(|v| v.is_finite())
            && self.linear_velocity.iter().all(|v| v.is_finite())
            && self.angular_velocity.iter().all(|v| v.is_finite())
    }
}

fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

fn to_rapier(v: Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The physical rig.
pub struct Rig {
    world: PhysicsWorld,
    tray: RigidBodyHandle,
    handles: [Vector3<f64>; 2],
}

impl Rig {
    /// Builds floor, table and tray; the tray rests centred on the table
    /// at the start position, long axis across the heading (along y for the
    /// default heading +x). Table and tray are turned by the heading about
    /// the vertical; the floor is centred 1.5 m ahead of the start. For the
    /// default start the bodies are built exactly as before start poses
    /// existed (no rotation set), so the default study keeps its bytes.
    #[must_use]
    pub fn new(p: &RigParams, start: &StartPose) -> Self {
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -9.81),
            ..PhysicsWorld::default()
        };
        world.integration_parameters.dt = p.physics_dt as f32;
        let [sx0, sy0] = start.position;
        let [cx, cy] = start.forward();
        let at = |ahead: f64, z: f32| {
            Vector::new((sx0 + ahead * cx) as f32, (sy0 + ahead * cy) as f32, z)
        };
        let turned = |b: RigidBodyBuilder| {
            if start.is_default() {
                b
            } else {
                b.rotation(Vector::new(0.0, 0.0, start.heading_deg.to_radians() as f32))
            }
        };
        // Floor: a thick slab with its top at z = 0.
        world.insert(
            turned(RigidBodyBuilder::fixed().translation(at(1.5, -0.5))),
            ColliderBuilder::cuboid(6.0, 6.0, 0.5).friction(p.friction as f32),
        );
        // Start table, its top at `table_height`.
        let th = p.table_height as f32;
        world.insert(
            turned(RigidBodyBuilder::fixed().translation(at(0.0, 0.5 * th))),
            ColliderBuilder::cuboid(
                0.5 * p.table_size[0] as f32,
                0.5 * p.table_size[1] as f32,
                0.5 * th,
            )
            .friction(p.friction as f32),
        );
        let [sx, sy, sz] = p.tray_size.map(|v| v as f32);
        let tray = world
            .insert(
                turned(
                    RigidBodyBuilder::dynamic()
                        .translation(at(0.0, th + 0.5 * sz))
                        .can_sleep(false),
                ),
                ColliderBuilder::cuboid(0.5 * sx, 0.5 * sy, 0.5 * sz)
                    .mass(p.tray_mass as f32)
                    .friction(p.friction as f32),
            )
            .0;
        let o = p.handle_offset;
        Rig {
            world,
            tray,
            handles: [Vector3::new(0.0, -o, 0.0), Vector3::new(0.0, o, 0.0)],
        }
    }

    /// Handle (grasp) points in the tray frame; index k is partner k + 1.
    #[must_use]
    pub fn handle_points(&self) -> [Vector3<f64>; 2] {
        self.handles
    }

    /// The tray's mass as rapier computed it, kg.
    #[must_use]
    pub fn tray_mass(&self) -> f64 {
        f64::from(self.world.bodies[self.tray].mass())
    }

    /// The tray's current state.
    #[must_use]
    pub fn tray(&self) -> TrayState {
        let b = &self.world.bodies[self.tray];
        let q = b.rotation();
        TrayState {
            position: to_na(b.translation()),
            orientation: UnitQuaternion::new_normalize(Quaternion::new(
                f64::from(q.w),
                f64::from(q.x),
                f64::from(q.y),
                f64::from(q.z),
            )),
            linear_velocity: to_na(b.linvel()),
            angular_velocity: to_na(b.angvel()),
        }
    }

    /// Sets the external actions for the next step: a force at each world
    /// point plus a torque. Previous forces and torques are cleared.
    pub fn set_actions(&mut self, actions: &[(Vector3<f64>, Vector3<f64>, Vector3<f64>)]) {
        let b = &mut self.world.bodies[self.tray];
        b.reset_forces(false);
        b.reset_torques(false);
        for &(force, point, torque) in actions {
            b.add_force_at_point(to_rapier(force), to_rapier(point), false);
            b.add_torque(to_rapier(torque), false);
        }
    }

    /// Advances the world by one physics step.
    pub fn step(&mut self) {
        self.world.step();
    }
}
