//! Collects FMU log messages per instance. FMI 2.0 messages arrive through the `fmi` crate's
//! variadic C logger, which forwards them to the `log` crate with the instance name as
//! target; FMI 3.0 messages arrive through our own callback with the sink as environment.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

const KEEP: usize = 32;

#[derive(Clone, Default)]
pub struct Sink(pub Arc<Mutex<Vec<String>>>);

impl Sink {
    pub fn push(&self, msg: String) {
        let mut v = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if v.len() == KEEP {
            v.remove(0);
        }
        v.push(msg);
    }
    pub fn all(&self) -> Vec<String> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

fn registry() -> &'static Mutex<HashMap<String, Sink>> {
    static R: OnceLock<Mutex<HashMap<String, Sink>>> = OnceLock::new();
    R.get_or_init(|| {
        // Another logger may already be installed (e.g. by an embedding program): then FMI 2.0
        // messages go there and errors carry only the status.
        let _ = log::set_logger(&CAPTURE);
        log::set_max_level(log::LevelFilter::Info);
        Mutex::new(HashMap::new())
    })
}

pub fn register(name: &str) -> Sink {
    let s = Sink::default();
    registry().lock().unwrap_or_else(|e| e.into_inner()).insert(name.to_string(), s.clone());
    s
}

pub fn unregister(name: &str) {
    registry().lock().unwrap_or_else(|e| e.into_inner()).remove(name);
}

struct Capture;
static CAPTURE: Capture = Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.module_path() != Some("logger") {
            return;
        }
        let sink = registry().lock().unwrap_or_else(|e| e.into_inner()).get(r.target()).cloned();
        if let Some(s) = sink {
            s.push(format!("{}", r.args()));
        }
    }
    fn flush(&self) {}
}

/// A call's status as a result: Ok for OK and Warning, otherwise the error with the messages
/// the instance logged. Inlined at every call: the master makes several calls per step.
#[inline(always)]
pub fn checked(ok: bool, instance: &str, sink: &Sink, call: &str, status: i32) -> super::FmiResult<()> {
    if ok {
        Ok(())
    } else {
        Err(failed(instance, sink, call, status))
    }
}

#[cold]
#[inline(never)]
fn failed(instance: &str, sink: &Sink, call: &str, status: i32) -> super::FmiError {
    super::FmiError { instance: instance.to_string(), call: call.into(), status, messages: sink.all() }
}
