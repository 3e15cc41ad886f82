//! Logging through the importer's callback.

pub use crate::fmu::interface::Category;
use fmi_sys::fmi2::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2Status_fmi2Error,
    fmi2Status_fmi2Fatal, fmi2Status_fmi2OK, fmi2Status_fmi2Warning,
};
use std::ffi::CString;

/// The fmi2Status a message of `category` is logged with.
fn status(category: Category) -> fmi2Status {
    match category {
        Category::Warning => fmi2Status_fmi2Warning,
        Category::Error => fmi2Status_fmi2Error,
        Category::Fatal => fmi2Status_fmi2Fatal,
        Category::All => fmi2Status_fmi2OK,
    }
}

/// The importer's logger, the instance name, and which categories are on.
///
/// Warnings, errors and fatal errors are on from instantiation; `logAll`
/// (informational messages) follows the `loggingOn` argument of
/// fmi2Instantiate. fmi2SetDebugLogging switches any of them.
#[derive(Clone, Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; 4],
}

// The environment pointer is the importer's opaque handle, only passed back.
unsafe impl Send for Logger {}

/// Makes `message` safe for every importer: some pass it to printf as the
/// format, others print it as it is, so it must contain no `%`; and it must
/// contain no NUL.
pub fn finished_message(message: &str) -> CString {
    let cleaned: String = message
        .replace('%', " percent")
        .chars()
        .filter(|c| *c != '\0')
        .collect();
    CString::new(cleaned).unwrap_or_default()
}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name: finished_message(instance_name),
            enabled: [true, true, true, logging_on],
        }
    }

    pub fn set(&mut self, category: Category, on: bool) {
        self.enabled[category as usize] = on;
    }

    pub fn set_all(&mut self, on: bool) {
        self.enabled = [on; 4];
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled[category as usize]
    }

    /// Sends `message` in `category` to the importer if that category is on.
    pub fn log(&self, category: Category, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        if let Some(cb) = self.callback {
            let msg = finished_message(message);
            // SAFETY: the importer gave this callback for this purpose; every
            // string is a valid NUL-terminated C string that outlives the call.
            unsafe {
                cb(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status(category),
                    category.name().as_ptr(),
                    msg.as_ptr(),
                );
            }
        }
    }
}
