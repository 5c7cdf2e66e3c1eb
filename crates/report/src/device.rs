//! Device files of identified devices (`haptic-iss identify --save-device`, Python's
//! `identify(save_device=...)`): the device [`device_to_save`] keeps, with the fit's
//! [`Provenance`] as the `[identification]` table, written whole or not at all.

use anyhow::{anyhow, Context, Result};
use haptic_iss_identify::report::{device_to_save, Provenance};
use haptic_iss_identify::Identification;
use haptic_iss_sim::device_file::DeviceFile;
use std::path::Path;

/// The device file of an identification fitted to the log named `log` (its file name).
pub fn identified_device_file(id: &Identification, log: &str) -> Result<DeviceFile> {
    let device = device_to_save(id)
        .map_err(|e| anyhow!("cannot save the device: {e}; check the log and the filter settings"))?;
    let provenance = toml::Table::try_from(Provenance::of(id, log)).context("cannot save the device's provenance")?;
    Ok(DeviceFile::new(device, Some(provenance)))
}

/// Writes `file` to `path` (see [`crate::io::write_atomic`]).
pub fn write_device_file(path: &Path, file: &DeviceFile) -> Result<()> {
    let text = file
        .to_toml()
        .with_context(|| format!("cannot write {}", path.display()))?;
    crate::io::write_atomic(path, text.as_bytes())
}
