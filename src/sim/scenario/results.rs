//! What a scenario reports for `run --json`: one typed struct per family, serialised by serde.

use super::auv::AuvResults;
use super::comparison::ComparisonResults;
use super::lie_bracket::LieBracketResults;
use super::parking::ParkingResults;
use super::physics::car::CarPhysicsResults;
use super::physics::hopper::HopperPhysicsResults;
use super::physics::unicycle::UnicyclePhysicsResults;
use super::saturated::SaturatedResults;
use super::smooth::SmoothResults;
use super::uav::results::{UavFormationResults, UavSearchResults};
use serde::Serialize;

/// A scenario's own results, by family. `run --json` merges the fields into its top-level object
/// (after `scenario`, `scene`, `duration`, `steps` and `final_state`), keys in sorted order.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Results {
    /// Section 2.2.
    LieBracket(LieBracketResults),
    /// Section 3.1.
    Parking(ParkingResults),
    /// Chapter 4.
    Smooth(SmoothResults),
    /// Section 4.5.
    Comparison(ComparisonResults),
    /// Chapter 5.
    Saturated(SaturatedResults),
    /// Chapter 6.
    Auv(AuvResults),
    /// Section 7.4.
    UavSearch(UavSearchResults),
    /// Section 7.3.
    UavFormation(UavFormationResults),
    /// Chapter 1 on physics: the car.
    CarPhysics(CarPhysicsResults),
    /// Chapter 1 on physics: the differential-drive unicycle.
    UnicyclePhysics(UnicyclePhysicsResults),
    /// Chapter 1 on physics: the hopping robot in flight.
    HopperPhysics(HopperPhysicsResults),
    /// A scenario defined outside nhsim's families (a test's, an experiment's): its own fields.
    Custom(serde_json::Map<String, serde_json::Value>),
}

macro_rules! accessors {
    ($($name:ident => $variant:ident($ty:ty)),* $(,)?) => {
        impl Results {
            $(
                #[doc = concat!("The results when they are a `", stringify!($variant), "` family's.")]
                pub fn $name(&self) -> Option<&$ty> {
                    match self {
                        Results::$variant(r) => Some(r),
                        _ => None,
                    }
                }
            )*
        }
    };
}

accessors! {
    lie_bracket => LieBracket(LieBracketResults),
    parking => Parking(ParkingResults),
    smooth => Smooth(SmoothResults),
    comparison => Comparison(ComparisonResults),
    saturated => Saturated(SaturatedResults),
    auv => Auv(AuvResults),
    uav_search => UavSearch(UavSearchResults),
    uav_formation => UavFormation(UavFormationResults),
    car_physics => CarPhysics(CarPhysicsResults),
    unicycle_physics => UnicyclePhysics(UnicyclePhysicsResults),
    hopper_physics => HopperPhysics(HopperPhysicsResults),
}

impl Results {
    /// The fields as the JSON object `run --json` merges in.
    pub fn to_json_map(&self) -> serde_json::Map<String, serde_json::Value> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => serde_json::Map::new(),
        }
    }
}
