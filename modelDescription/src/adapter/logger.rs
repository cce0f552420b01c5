//! Logging through the host's callback: the message is always passed as the argument of a `"%s"`
//! format, so `%` and `#` in text are never re-interpreted (spec/fmi2.md §1.4). Categories are the
//! declared ones; warnings, discards and errors are logged even with loggingOn = false until SetDebugLogging mutes them.

use super::ffi::{Fmi2CallbackLogger, Fmi2ComponentEnvironment, Status};
use std::cell::RefCell;
use std::ffi::CString;

/// The host's logger, copied at Instantiate (no pointer argument of the call is retained).
pub struct Logger {
    callback: Option<Fmi2CallbackLogger>,
    environment: Fmi2ComponentEnvironment,
    instance_name: CString,
    categories: Vec<CString>,
    enabled: RefCell<Vec<bool>>,
}

/// Category indices of the standard categories (their order in description::STANDARD_CATEGORIES).
pub const LOG_EVENTS: usize = 0;
pub const LOG_STATUS_WARNING: usize = 1;
pub const LOG_STATUS_DISCARD: usize = 2;
pub const LOG_STATUS_ERROR: usize = 3;
pub const LOG_STATUS_FATAL: usize = 4;
pub const LOG_ALL: usize = 5;

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
}

impl Logger {
    pub fn new(
        callback: Option<Fmi2CallbackLogger>,
        environment: Fmi2ComponentEnvironment,
        instance_name: &str,
        categories: &[String],
        logging_on: bool,
    ) -> Logger {
        let mut enabled = vec![logging_on; categories.len()];
        // Status messages (a refused value, a discarded step, an error) are not debug output:
        // they are on from the start whatever loggingOn says; SetDebugLogging can mute them.
        for c in [LOG_STATUS_WARNING, LOG_STATUS_DISCARD, LOG_STATUS_ERROR, LOG_STATUS_FATAL] {
            if let Some(e) = enabled.get_mut(c) {
                *e = true;
            }
        }
        Logger {
            callback,
            environment,
            instance_name: c_string(instance_name),
            categories: categories.iter().map(|c| c_string(c)).collect(),
            enabled: RefCell::new(enabled),
        }
    }

    /// A logger with no callback (used where the host gave none).
    pub fn silent(categories: &[String]) -> Logger {
        Logger::new(None, std::ptr::null_mut(), "", categories, false)
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// fmi2SetDebugLogging: switch the named categories (all when `names` is empty).
    /// Returns the first unknown name, if any (nothing is changed then).
    pub fn set_debug_logging(&self, on: bool, names: &[String]) -> Result<(), String> {
        let mut idx = Vec::with_capacity(names.len());
        for n in names {
            match self.categories.iter().position(|c| c.to_str() == Ok(n.as_str())) {
                Some(i) => idx.push(i),
                None => return Err(n.clone()),
            }
        }
        let mut en = self.enabled.borrow_mut();
        if names.is_empty() || idx.contains(&LOG_ALL) {
            en.iter_mut().for_each(|e| *e = on);
        } else {
            for i in idx {
                en[i] = on;
            }
        }
        Ok(())
    }

    pub fn is_enabled(&self, category: usize) -> bool {
        let en = self.enabled.borrow();
        en.get(category).copied().unwrap_or(false)
    }

    /// Log `message` under `category` if that category is enabled.
    pub fn log(&self, status: Status, category: usize, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let Some(cb) = self.callback else { return };
        let msg = c_string(message);
        let cat = self.categories.get(category).map(|c| c.as_ptr()).unwrap_or(std::ptr::null());
        // SAFETY: the callback and environment were given by the host for this instance; every
        // string is NUL-terminated and outlives the call; the format is a literal "%s".
        unsafe {
            cb(self.environment, self.instance_name.as_ptr(), status as i32, cat, c"%s".as_ptr(), msg.as_ptr());
        }
    }

    /// Log a refused call: under logStatusError / logStatusDiscard / logStatusWarning by status.
    pub fn status(&self, status: Status, message: &str) {
        let cat = match status {
            Status::Warning => LOG_STATUS_WARNING,
            Status::Discard => LOG_STATUS_DISCARD,
            Status::Error => LOG_STATUS_ERROR,
            Status::Fatal => LOG_STATUS_FATAL,
            _ => LOG_ALL,
        };
        self.log(status, cat, message);
    }

    pub fn event(&self, message: &str) {
        self.log(Status::Ok, LOG_EVENTS, message);
    }

    pub fn debug(&self, message: &str) {
        self.log(Status::Ok, LOG_ALL, message);
    }

    pub fn warning(&self, message: &str) {
        self.log(Status::Warning, LOG_STATUS_WARNING, message);
    }

    /// Log under a model-specific category by name (ignored if the name is not declared).
    pub fn category(&self, name: &str, status: Status, message: &str) {
        if let Some(i) = self.categories.iter().position(|c| c.to_str() == Ok(name)) {
            self.log(status, i, message);
        }
    }
}
