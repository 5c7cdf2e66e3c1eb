//! Device plugins: a shared library that fills [`HissDeviceCallbacks`] from its entry
//! point [`HISS_DEVICE_PLUGIN_SYMBOL`], loaded by `haptic-iss run --device c
//! --device-lib FILE` (or by [`load_device_plugin`] from Rust), so that a vendor SDK
//! drives the CLI's loop without a line of Rust. `examples/c/device_plugin.c` is one.

use crate::runtime::CDevice;
use crate::HissDeviceCallbacks;
use core::ffi::c_char;
use haptic_iss_core::SamplingPeriod;
use haptic_iss_runtime::{Actuation, Device, DeviceError, Reading};
use std::ffi::CString;
use std::path::Path;

/// The entry point a device plugin exports as `hiss_device_plugin`: fill `*out` (every
/// callback gets `out->user`) from the NUL-terminated `args` (`--device-args`, may be
/// empty), and return 0, or a non-zero code when the device cannot be used.
pub type HissDevicePluginFn = unsafe extern "C" fn(out: *mut HissDeviceCallbacks, args: *const c_char) -> i32;

/// Name of the entry point a plugin exports.
pub const HISS_DEVICE_PLUGIN_SYMBOL: &str = "hiss_device_plugin";

/// A device from a plugin: its callbacks and the library that holds their code (kept
/// loaded for as long as the device lives).
pub struct PluginDevice {
    device: CDevice,
    _library: libloading::Library,
}

/// Loads the plugin at `path` and asks it for its device with `args`.
///
/// # Errors
/// A message naming the file and what went wrong: it cannot be loaded, it does not
/// export `hiss_device_plugin`, its entry point returned a code, or it left `read`
/// or `write` NULL.
///
/// # Safety
/// Loading runs the library's initialisers and calling its entry point runs its code:
/// the file must be a device plugin built against `haptic_iss.h`.
pub unsafe fn load_device_plugin(path: &Path, args: &str) -> Result<PluginDevice, String> {
    let shown = path.display();
    // A bare file name would be looked up on the library search path (dlopen), not in
    // the working directory where the user's file is: load it by its own path.
    let path = if path.components().count() == 1 {
        std::path::Path::new(".").join(path)
    } else {
        path.to_path_buf()
    };
    // SAFETY: the caller vouches for the library (see above).
    let library = unsafe { libloading::Library::new(&path) }.map_err(|e| format!("cannot load {shown}: {e}"))?;
    let args = CString::new(args).map_err(|_| "--device-args contains a NUL byte".to_string())?;
    let mut callbacks = HissDeviceCallbacks {
        user: core::ptr::null_mut(),
        open: None,
        read: None,
        write: None,
        close: None,
    };
    {
        // SAFETY: the symbol's type is the documented entry point's.
        let entry: libloading::Symbol<'_, HissDevicePluginFn> = unsafe {
            library.get(HISS_DEVICE_PLUGIN_SYMBOL.as_bytes())
        }
        .map_err(|e| format!("{shown} is not a device plugin: it does not export {HISS_DEVICE_PLUGIN_SYMBOL} ({e})"))?;
        // SAFETY: valid out-pointer and NUL-terminated args; the plugin's code is the caller's.
        let code = unsafe { entry(&mut callbacks, args.as_ptr()) };
        if code != 0 {
            return Err(format!(
                "{shown}: {HISS_DEVICE_PLUGIN_SYMBOL} returned {code}, expected 0"
            ));
        }
    }
    if callbacks.read.is_none() || callbacks.write.is_none() {
        return Err(format!(
            "{shown}: {HISS_DEVICE_PLUGIN_SYMBOL} left read or write NULL, expected both set"
        ));
    }
    Ok(PluginDevice {
        device: CDevice(callbacks),
        _library: library,
    })
}

impl Device for PluginDevice {
    fn name(&self) -> &'static str {
        "c"
    }
    fn open(&mut self, period: SamplingPeriod) -> Result<(), DeviceError> {
        self.device.open(period)
    }
    fn read(&mut self) -> Result<Reading, DeviceError> {
        self.device.read()
    }
    fn write(&mut self, actuation: &Actuation<'_>) -> Result<(), DeviceError> {
        self.device.write(actuation)
    }
    fn close(&mut self) {
        self.device.close();
    }
}
