//! Cold packing time and packing identity: packs wheels of one designation with the
//! disk cache off and prints, per seed, the thread CPU time of `PackedWheel::pack` and a
//! FNV-1a 64 hash of every bit of the packing (positions, radii, bonds in order, dense volume
//! fraction, shrink factor). With a directory, it also writes those bits to `DIR/WHEEL-SEED.bin`
//! so that two builds of the code can be compared byte for byte (`cmp`).
//!
//! cargo run --release --example pack_timing -- WHEEL FIRST_SEED LAST_SEED [DIR]
//! The parameters are those of the wheel's first validation case.
use grinding_contact::packing::Packing;
use grinding_contact::pipeline::PackedWheel;
use grinding_contact::validation;

#[repr(C)]
struct Timespec {
    seconds: i64,
    nanoseconds: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, time: *mut Timespec) -> i32;
}

/// CPU time of the calling thread [s] (Linux CLOCK_THREAD_CPUTIME_ID).
fn thread_cpu_s() -> f64 {
    let mut t = Timespec { seconds: 0, nanoseconds: 0 };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let status = unsafe { clock_gettime(3, &mut t) };
    assert_eq!(status, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    t.seconds as f64 + 1e-9 * t.nanoseconds as f64
}

/// Every bit of a packing, in order, little-endian.
fn packing_bytes(p: &Packing) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend((p.positions.len() as u64).to_le_bytes());
    for x in &p.positions {
        for k in 0..3 {
            out.extend(x[k].to_bits().to_le_bytes());
        }
    }
    for r in &p.radii {
        out.extend(r.to_bits().to_le_bytes());
    }
    out.extend((p.bonds.len() as u64).to_le_bytes());
    for b in &p.bonds {
        out.extend(b[0].to_le_bytes());
        out.extend(b[1].to_le_bytes());
    }
    out.extend(p.dense_volume_fraction.to_bits().to_le_bytes());
    out.extend(p.shrink_factor.to_bits().to_le_bytes());
    out
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let wheel = args.get(1).cloned().unwrap_or_else(|| "A46I8V".into());
    let first: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1);
    let last: u64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(first);
    let dir = args.get(4);
    let case = validation::validation_cases().unwrap().into_iter().find(|c| c.wheel == wheel).unwrap();
    let (mut parameters, _) = validation::parameters_for_case(&case).unwrap();
    parameters.packing.cache = "off".into();
    for seed in first..=last {
        let start = thread_cpu_s();
        let packed = PackedWheel::pack(&parameters, seed).unwrap();
        let cpu_s = thread_cpu_s() - start;
        let bytes = packing_bytes(&packed.packing);
        if let Some(dir) = dir {
            std::fs::write(format!("{dir}/{wheel}-{seed}.bin"), &bytes).unwrap();
        }
        println!(
            "{{\"wheel\":\"{wheel}\",\"seed\":{seed},\"cpu_s\":{cpu_s:.4},\"wall_s\":{:.4},\"elements\":{},\"bonds\":{},\"hash\":\"{:016x}\"}}",
            packed.build_s,
            packed.packing.radii.len(),
            packed.packing.bonds.len(),
            fnv1a(&bytes)
        );
    }
}
