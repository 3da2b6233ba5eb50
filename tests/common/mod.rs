//! Shared helpers of the integration tests: a validated lavapipe context.
#![allow(dead_code)]

use glint::gpu::{Context, DeviceSelector};

/// A context with the validation layer on (tests always validate). The device is the
/// automatic choice, or GLINT_TEST_DEVICE when set.
pub fn context() -> Context {
    let sel = std::env::var("GLINT_TEST_DEVICE").map(|s| DeviceSelector::parse(&s)).unwrap_or_default();
    Context::with_validation(&sel, true).expect("Vulkan context with validation")
}

/// Fails the test if the validation layer reported any error in this process.
pub fn assert_no_validation_errors() {
    let n = Context::validation_errors();
    assert_eq!(n, 0, "validation errors: {:#?}", Context::validation_messages());
}
