//! [`SynthLayout`]: where the robot, the human and the pole stand in the world of the synthetic motions.

use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};

use super::SynthError;

/// One of the human's hands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Hand {
    /// The right hand (`RightPalm`); at world `+y` since the human faces `−x`.
    Right,
    /// The left hand (`LeftPalm`); at world `−y`.
    Left,
}

impl Hand {
    /// Both hands, right first.
    pub const BOTH: [Hand; 2] = [Hand::Right, Hand::Left];

    /// Name of the palm contact frame of the human model (`RightPalm`, `LeftPalm`).
    pub fn palm_frame(self) -> &'static str {
        match self {
            Hand::Right => "RightPalm",
            Hand::Left => "LeftPalm",
        }
    }

    /// `+1` for the right hand (world `+y`), `−1` for the left.
    pub fn world_y_sign(self) -> f64 {
        match self {
            Hand::Right => 1.0,
            Hand::Left => -1.0,
        }
    }
}

/// The world of the synthetic motions (SI units, radians).
///
/// The world is the robot's reference frame: the midpoint between the robot's feet at the origin, the robot
/// facing `+x`, `z` up. The human stands facing the robot: its reference frame (the midpoint between its
/// feet, on the ground) is at `(human_distance, 0, 0)` with yaw `π`, so the human faces `−x` and its right
/// hand is on the world's `+y` side. The pole is horizontal along world `y`, its centre at
/// `(human_distance / 2, 0, pole_height)`; the pole frame has the world's axes (its `y` axis is the pole's
/// axis). The human grips it with both palms at world `y = ±grip_half_width`, on the pole's surface: the palm
/// frames' `x` (the fingers) point towards the robot and down by `grip_pitch`, continuing forearms that point
/// forward-down, and their `z` (the palm normal, from the pole into the hand) is tilted from vertical towards
/// the robot by the same angle.
///
/// The defaults suit the generated 1.75 m, 70 kg male (shoulders 1.42 m high, arm 0.59 m from shoulder to
/// palm centre): with the human 0.8 m from the robot and the pole at 1.05 m, 0.4 m in front of each, the
/// grip posture has the upper arms pointing forward-down, the elbows bent about 30°, the wrists extended
/// about 19° and the trunk nearly upright (10° of spine flexion), the hands a little wider than the
/// shoulders. (Further away or lower, the human has to bend forward to reach the pole.)
#[derive(Clone, Debug, PartialEq)]
pub struct SynthLayout {
    /// Distance (m) along world `x` from the robot's reference frame to the human's: default 0.8.
    pub human_distance: f64,
    /// Height (m) of the pole's axis above the ground: default 1.05.
    pub pole_height: f64,
    /// Length (m) of the pole: default 1.0.
    pub pole_length: f64,
    /// Radius (m) of the pole: default 0.015 (a 3 cm bar). The palm frames sit on its surface.
    pub pole_radius: f64,
    /// Distance (m) of each palm from the pole's centre along the pole: default 0.35.
    pub grip_half_width: f64,
    /// Tilt (rad) of the palms about the pole's axis (fingers down from horizontal, normals from vertical
    /// towards the robot): default 0.35 (20°), which keeps the wrists near neutral with the forearms pointing
    /// forward-down.
    pub grip_pitch: f64,
}

impl Default for SynthLayout {
    fn default() -> Self {
        SynthLayout {
            human_distance: 0.8,
            pole_height: 1.05,
            pole_length: 1.0,
            pole_radius: 0.015,
            grip_half_width: 0.35,
            grip_pitch: 0.35,
        }
    }
}

impl SynthLayout {
    /// Checks that every field is finite and in a plausible range (distances positive, the grip on the
    /// pole, the pitch within ±60°).
    pub fn validate(&self) -> Result<(), SynthError> {
        let bad = |problem: String| Err(SynthError::InvalidLayout { problem });
        let fields = [
            ("human_distance", self.human_distance),
            ("pole_height", self.pole_height),
            ("pole_length", self.pole_length),
            ("pole_radius", self.pole_radius),
            ("grip_half_width", self.grip_half_width),
            ("grip_pitch", self.grip_pitch),
        ];
        for (name, v) in fields {
            if !v.is_finite() {
                return bad(format!("{name} = {v} is not finite"));
            }
        }
        for (name, v) in &fields[..5] {
            if *v <= 0.0 {
                return bad(format!("{name} = {v} must be positive"));
            }
        }
        if self.grip_half_width >= 0.5 * self.pole_length {
            return bad(format!(
                "the grips at ±{} m lie beyond the ends of a {} m pole",
                self.grip_half_width, self.pole_length
            ));
        }
        if self.grip_pitch.abs() > 60f64.to_radians() {
            return bad(format!("grip_pitch = {} rad is beyond ±60°", self.grip_pitch));
        }
        Ok(())
    }

    /// Placement of the human's reference frame (feet midpoint, facing `−x`) in the world.
    pub fn world_from_human(&self) -> Se3 {
        Se3::new(
            Mat3::rot_z(std::f64::consts::PI),
            Vec3::new(self.human_distance, 0.0, 0.0),
        )
    }

    /// Initial placement of the pole frame in the world: centre `(human_distance / 2, 0, pole_height)`, world
    /// axes (the pole's axis is the frame's `y`).
    pub fn world_from_pole(&self) -> Se3 {
        Se3::from_translation(Vec3::new(0.5 * self.human_distance, 0.0, self.pole_height))
    }

    /// The grip point of `hand` on the pole's axis, in the pole frame: `(0, ±grip_half_width, 0)`.
    pub fn grip_point_in_pole(&self, hand: Hand) -> Vec3 {
        Vec3::new(0.0, hand.world_y_sign() * self.grip_half_width, 0.0)
    }

    /// The grip point of `hand` on the pole's axis in the world, with the pole at its initial placement.
    pub fn grip_point(&self, hand: Hand) -> Vec3 {
        self.world_from_pole().act_point(self.grip_point_in_pole(hand))
    }

    /// Placement of `hand`'s palm contact frame in the pole frame: on the pole's surface along the palm normal
    /// from the grip point; `x` (the fingers) towards the robot (`−x`) and down by `grip_pitch`, `z` (the palm
    /// normal) tilted from vertical towards the robot by `grip_pitch`, `y = z × x`.
    pub fn pole_from_palm(&self, hand: Hand) -> Se3 {
        // Yaw π turns the fingers towards the robot (−x); the pitch about the pole's axis (y) then tilts the
        // fingers down and the normal towards the robot.
        let rotation = Mat3::rot_z(std::f64::consts::PI) * Mat3::rot_y(self.grip_pitch);
        let normal = rotation.col(2);
        Se3::new(
            rotation,
            self.grip_point_in_pole(hand) + normal * self.pole_radius,
        )
    }

    /// Initial placement of `hand`'s palm contact frame in the world.
    pub fn world_from_palm(&self, hand: Hand) -> Se3 {
        self.world_from_pole() * self.pole_from_palm(hand)
    }
}
