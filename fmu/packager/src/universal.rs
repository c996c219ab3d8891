//! Universal ("fat") Mach-O files: FMI 2.0 has one macOS folder, `darwin64`, so the arm64
//! and x86_64 builds go there as one file that macOS loads either half of (the layout of
//! `<mach-o/fat.h>`: a big-endian header, one record per architecture, the thin files at
//! page-aligned offsets).

use std::io;

/// `MH_MAGIC_64` as the first four bytes of a little-endian 64-bit Mach-O file.
const THIN_MAGIC: [u8; 4] = [0xcf, 0xfa, 0xed, 0xfe];
/// `FAT_MAGIC`, big-endian.
const FAT_MAGIC: u32 = 0xcafe_babe;
/// `CPU_TYPE_ARM64`: its slices are aligned to 16 KiB pages, the others to 4 KiB.
const CPU_TYPE_ARM64: u32 = 0x0100_000c;

/// The universal file holding the thin 64-bit Mach-O files `slices`, the 4 KiB-aligned ones
/// first: the 16 KiB-aligned arm64 slice comes last, so the header is padded to 4 KiB, not to
/// 16 KiB (the FMUs' two builds: 8,768 B less padding than with arm64 first).
pub fn merge(slices: &[Vec<u8>]) -> io::Result<Vec<u8>> {
    let mut thin: Vec<(u32, u32, u32, &[u8])> = Vec::new();
    for slice in slices {
        if slice.len() < 12 || slice[..4] != THIN_MAGIC {
            return Err(io::Error::new(io::ErrorKind::InvalidData, "not a 64-bit little-endian Mach-O file"));
        }
        let word = |at: usize| u32::from_le_bytes(slice[at..at + 4].try_into().expect("four bytes"));
        let (cpu_type, cpu_subtype) = (word(4), word(8));
        if thin.iter().any(|&(t, ..)| t == cpu_type) {
            return Err(io::Error::new(io::ErrorKind::InvalidData, "two Mach-O files for one architecture"));
        }
        let align: u32 = if cpu_type == CPU_TYPE_ARM64 { 14 } else { 12 };
        thin.push((cpu_type, cpu_subtype, align, slice));
    }
    thin.sort_by_key(|&(_, _, align, _)| align);
    let mut records: Vec<(u32, u32, u64, u64, u32)> = Vec::new();
    let mut offset = 8 + 20 * slices.len() as u64;
    for &(cpu_type, cpu_subtype, align, slice) in &thin {
        offset = offset.next_multiple_of(1 << align);
        records.push((cpu_type, cpu_subtype, offset, slice.len() as u64, align));
        offset += slice.len() as u64;
    }
    let too_large = || io::Error::new(io::ErrorKind::InvalidData, "a universal file past 4 GiB");
    let mut out = Vec::with_capacity(offset as usize);
    out.extend(FAT_MAGIC.to_be_bytes());
    out.extend((slices.len() as u32).to_be_bytes());
    for &(cpu_type, cpu_subtype, at, size, align) in &records {
        for value in [cpu_type, cpu_subtype, u32::try_from(at).map_err(|_| too_large())?, size as u32, align] {
            out.extend(value.to_be_bytes());
        }
    }
    for (&(.., slice), &(_, _, at, ..)) in thin.iter().zip(&records) {
        out.resize(at as usize, 0);
        out.extend(slice);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thin(cpu_type: u32, cpu_subtype: u32, len: usize) -> Vec<u8> {
        let mut file = THIN_MAGIC.to_vec();
        file.extend(cpu_type.to_le_bytes());
        file.extend(cpu_subtype.to_le_bytes());
        file.resize(len, 0xab);
        file
    }

    #[test]
    fn slices_sit_page_aligned_behind_the_header_arm64_last() {
        let (x86, arm) = (thin(0x0100_0007, 3, 5000), thin(CPU_TYPE_ARM64, 0, 100));
        let fat = merge(&[arm.clone(), x86.clone()]).unwrap();
        assert_eq!(fat, merge(&[x86.clone(), arm.clone()]).unwrap());
        let be = |at: usize| u32::from_be_bytes(fat[at..at + 4].try_into().unwrap());
        assert_eq!((be(0), be(4)), (FAT_MAGIC, 2));
        assert_eq!([be(8), be(12), be(16), be(20), be(24)], [0x0100_0007, 3, 4096, 5000, 12]);
        assert_eq!([be(28), be(32), be(36), be(40), be(44)], [CPU_TYPE_ARM64, 0, 16384, 100, 14]);
        assert_eq!(&fat[4096..9096], &x86[..]);
        assert_eq!(&fat[16384..], &arm[..]);
    }

    #[test]
    fn refuses_what_is_not_a_thin_file_or_repeats_an_architecture() {
        assert!(merge(&[b"\x7fELF............".to_vec()]).is_err());
        assert!(merge(&[thin(CPU_TYPE_ARM64, 0, 64), thin(CPU_TYPE_ARM64, 0, 64)]).is_err());
    }
}
