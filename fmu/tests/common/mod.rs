pub mod master;

/// FMI 2.0 callbacks without a logger or an allocator: the tests read the statuses.
#[allow(dead_code)] // each test file compiles this module; not every one uses it
pub fn silent_callbacks() -> ftc_fmu::fmi2::CallbackFunctions {
    ftc_fmu::fmi2::CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}
