//! Where an FMU keeps the binary for this host: the platform folder each standard names
//! (FMI 2.0 `linux64`, FMI 3.0 `x86_64-linux`, ...) and the shared-library suffix, from the
//! target this program was built for.

use std::path::PathBuf;

/// FMI 2.0 platform folder (`<os><bits>`).
pub fn fmi2_folder() -> String {
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        "windows" => "win",
        other => other,
    };
    format!("{os}{}", usize::BITS)
}

/// FMI 3.0 platform tuple (`<arch>-<os>`).
pub fn fmi3_folder() -> String {
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        other => other,
    };
    let arch = std::env::consts::ARCH;
    format!("{arch}-{os}")
}

/// The platform folder of FMI version `fmi_version` (FMI 1.0's are FMI 2.0's).
pub fn folder(fmi_version: u8) -> String {
    if fmi_version <= 2 {
        fmi2_folder()
    } else {
        fmi3_folder()
    }
}

/// `binaries/<platform>/<identifier><suffix>`, relative to the extracted archive.
pub fn binary(fmi_version: u8, identifier: &str) -> PathBuf {
    PathBuf::from("binaries").join(folder(fmi_version)).join(format!("{identifier}{}", std::env::consts::DLL_SUFFIX))
}

/// The host as the standards' platform names put it, for messages.
pub fn describe() -> String {
    format!("{} (FMI 1.0, 2.0) / {} (FMI 3.0)", fmi2_folder(), fmi3_folder())
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(all(target_os = "linux", target_arch = "x86_64"))]
    fn linux_x86_64_folders_are_the_standards_names() {
        assert_eq!(super::binary(1, "M"), std::path::PathBuf::from("binaries/linux64/M.so"));
        assert_eq!(super::binary(2, "M"), std::path::PathBuf::from("binaries/linux64/M.so"));
        assert_eq!(super::binary(3, "M"), std::path::PathBuf::from("binaries/x86_64-linux/M.so"));
    }
}
