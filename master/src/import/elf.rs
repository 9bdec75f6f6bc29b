//! A look at an FMU's binary before `dlopen` runs its code: on Linux it must be an ELF shared
//! object for this machine (class, byte order, architecture), and every segment the loader
//! maps must lie inside the file. A truncated library is otherwise mapped past its end and
//! the host dies of SIGBUS on the first touch; a wrong-architecture one is reported by the
//! loader as "No such file or directory".

use std::path::Path;

/// Why a binary is not one this process can load.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum ElfError {
    #[error("cannot read it: {0}")]
    Read(String),
    #[error("it is not an ELF shared library (it starts with {0:02x?})")]
    NotElf(Vec<u8>),
    #[error("it is a {got}-bit library; this program is {want}-bit")]
    Class { got: u8, want: u8 },
    #[error("it is big-endian or of an unknown byte order")]
    ByteOrder,
    #[error("it is built for {got} (ELF machine {code}); this machine is {want}")]
    Machine { got: &'static str, code: u16, want: &'static str },
    #[error("it is not a shared object (ELF type {0})")]
    Type(u16),
    #[error("it is truncated: {what} ends at byte {end}, the file has {len}")]
    Truncated { what: &'static str, end: u64, len: u64 },
}

fn machine_name(code: u16) -> &'static str {
    match code {
        3 => "x86 (32-bit)",
        40 => "ARM (32-bit)",
        62 => "x86_64",
        183 => "aarch64",
        243 => "RISC-V",
        _ => "another architecture",
    }
}

fn host_machine() -> u16 {
    if cfg!(target_arch = "x86_64") {
        62
    } else if cfg!(target_arch = "aarch64") {
        183
    } else if cfg!(target_arch = "riscv64") {
        243
    } else {
        0
    }
}

/// Checks the ELF header and the program headers of `path` (64-bit little-endian hosts; other
/// hosts and other platforms pass: the loader checks there).
pub fn check(path: &Path) -> Result<(), ElfError> {
    if !cfg!(target_os = "linux") || !cfg!(target_endian = "little") || !cfg!(target_pointer_width = "64") {
        return Ok(());
    }
    let bytes = std::fs::read(path).map_err(|e| ElfError::Read(e.to_string()))?;
    check_bytes(&bytes)
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

pub(crate) fn check_bytes(b: &[u8]) -> Result<(), ElfError> {
    let len = b.len() as u64;
    let short = |what, end| ElfError::Truncated { what, end, len };
    if b.len() < 16 || &b[..4] != b"\x7fELF" {
        return Err(ElfError::NotElf(b.iter().take(4).copied().collect()));
    }
    if b[4] != 2 {
        return Err(ElfError::Class { got: if b[4] == 1 { 32 } else { b[4] }, want: 64 });
    }
    if b[5] != 1 {
        return Err(ElfError::ByteOrder);
    }
    if b.len() < 64 {
        return Err(short("the ELF header", 64));
    }
    let (ty, machine) = (u16_at(b, 16), u16_at(b, 18));
    let host = host_machine();
    if host != 0 && machine != host {
        return Err(ElfError::Machine { got: machine_name(machine), code: machine, want: machine_name(host) });
    }
    if ty != 3 {
        return Err(ElfError::Type(ty));
    }
    let (phoff, phentsize, phnum) = (u64_at(b, 32), u16_at(b, 54) as u64, u16_at(b, 56) as u64);
    let ph_end = phoff.saturating_add(phentsize.saturating_mul(phnum));
    if ph_end > len || (phnum > 0 && phentsize < 56) {
        return Err(short("the program header table", ph_end));
    }
    for i in 0..phnum {
        let at = (phoff + i * phentsize) as usize;
        // PT_LOAD: the segments the loader maps from the file
        if u32_at(b, at) == 1 {
            let (offset, filesz) = (u64_at(b, at + 8), u64_at(b, at + 32));
            let end = offset.saturating_add(filesz);
            if end > len {
                return Err(short("a loadable segment", end));
            }
        }
    }
    let (shoff, shentsize, shnum) = (u64_at(b, 40), u16_at(b, 58) as u64, u16_at(b, 60) as u64);
    let sh_end = shoff.saturating_add(shentsize.saturating_mul(shnum));
    if sh_end > len {
        return Err(short("the section header table", sh_end));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn own_library() -> Vec<u8> {
        // the C runtime every test binary links: a real shared object of this machine
        let maps = std::fs::read_to_string("/proc/self/maps").unwrap_or_default();
        let path =
            maps.lines().filter_map(|l| l.split_whitespace().nth(5)).find(|p| p.contains("libc.so") || p.contains("libc-")).unwrap_or("");
        std::fs::read(path).unwrap_or_default()
    }

    #[test]
    fn a_real_library_passes_and_broken_ones_are_named() {
        if !cfg!(target_os = "linux") {
            return;
        }
        let lib = own_library();
        assert!(!lib.is_empty(), "no libc found in /proc/self/maps");
        assert_eq!(check_bytes(&lib), Ok(()));
        let cut = &lib[..lib.len() / 2];
        assert!(matches!(check_bytes(cut), Err(ElfError::Truncated { .. })), "{:?}", check_bytes(cut));
        let mut other = lib.clone();
        other[18..20].copy_from_slice(&(if host_machine() == 183 { 62u16 } else { 183u16 }).to_le_bytes());
        assert!(matches!(check_bytes(&other), Err(ElfError::Machine { .. })));
        let mut c32 = lib.clone();
        c32[4] = 1;
        assert_eq!(check_bytes(&c32), Err(ElfError::Class { got: 32, want: 64 }));
        assert!(matches!(check_bytes(b"#!/bin/sh\necho hi\n"), Err(ElfError::NotElf(_))));
        assert!(matches!(check_bytes(&lib[..40]), Err(ElfError::Truncated { .. })));
    }
}
