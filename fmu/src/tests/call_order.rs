//! The state machine: calls out of order and refused arguments answer an error and change nothing.

use super::{initialise, instance, messages, resources};
use crate::layer::{Phase, Status};
use crate::vars::*;

#[test]
fn calls_out_of_order_are_refused_and_change_nothing() {
    let dir = resources("order", "");
    for version in [2u8, 3] {
        let mut i = instance(version, &dir);
        // doStep, getReal, terminate before initialisation.
        assert_eq!(i.do_step("doStep", 0.0, 0.01).0, Status::Error);
        assert_eq!(i.get_reals("getReal", &[VR_PROBE0]).0, Status::Error);
        assert_eq!(i.terminate("terminate"), Status::Error);
        assert_eq!(i.exit_initialization("exit"), Status::Error);
        assert_eq!(
            i.phase,
            Phase::Instantiated,
            "a refused call leaves the phase"
        );
        assert!(messages(&i)
            .iter()
            .any(|m| m.contains("doStep: not allowed in phase Instantiated")));
        initialise(&mut i);
        assert_eq!(i.enter_initialization("enter", None), Status::Error);
        // A wrong communication point, a non-positive step.
        assert_eq!(i.do_step("doStep", 0.5, 0.01).0, Status::Error);
        assert!(i
            .last_message
            .as_ref()
            .unwrap()
            .contains("but the FMU is at 0 s"));
        assert_eq!(i.phase, Phase::Stepping, "a refused doStep changes nothing");
        assert_eq!(i.do_step("doStep", 0.0, 0.0).0, Status::Error);
        assert_eq!(i.do_step("doStep", 0.0, f64::NAN).0, Status::Error);
        assert_eq!(i.model.time(), 0.0);
        // Reset goes back to Instantiated from anywhere.
        assert_eq!(i.reset("reset"), Status::Ok);
        assert_eq!(i.phase, Phase::Instantiated);
        initialise(&mut i);
        // Unknown value references, wrong types, NaN input, outputs and fixed parameters: refused, phase kept.
        assert_eq!(i.get_reals("getReal", &[9999]).0, Status::Error);
        assert_eq!(i.get_reals("getReal", &[VR_STATUS]).0, Status::Error);
        assert_eq!(
            i.set_reals("setReal", &[VR_PADDLE_POSITION], &[f64::NAN]),
            Status::Error
        );
        assert!(i
            .last_message
            .as_ref()
            .unwrap()
            .contains("not a finite number"));
        assert_eq!(i.set_reals("setReal", &[VR_PROBE0], &[1.0]), Status::Error);
        assert_eq!(i.set_reals("setReal", &[VR_DX], &[0.02]), Status::Error);
        assert!(i.last_message.as_ref().unwrap().contains("fixed parameter"));
        assert_eq!(
            i.get_reals("getReal", &[VR_PADDLE_POSITION]).1,
            [0.0],
            "NaN not applied"
        );
        assert_eq!(i.phase, Phase::Stepping);
        let gauges = i.get_reals("getReal", &[VR_GAUGES]);
        if version == 2 {
            assert_eq!(gauges.0, Status::Error, "FMI 2 has no arrays");
        } else {
            assert_eq!((gauges.0, gauges.1.len()), (Status::Ok, 2));
        }
        assert_eq!(i.do_step("doStep", 0.0, 0.01).0, Status::Ok);
        assert_eq!(i.terminate("terminate"), Status::Ok);
        assert_eq!(i.do_step("doStep", 0.01, 0.01).0, Status::Error);
        assert_eq!(i.phase, Phase::Terminated);
    }
}
