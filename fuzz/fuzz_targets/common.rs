// Shared by the targets: f64 values from the fuzzer's bytes, any bit pattern (NaN, ±∞, huge,
// subnormal) included.

pub fn f64s(data: &[u8]) -> impl Iterator<Item = f64> + '_ {
    data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
}

#[allow(dead_code)] // not every target uses it
pub fn points(data: &[u8]) -> Vec<nalgebra::Point3<f64>> {
    let v: Vec<f64> = f64s(data).collect();
    v.chunks_exact(3).map(|c| nalgebra::Point3::new(c[0], c[1], c[2])).collect()
}
