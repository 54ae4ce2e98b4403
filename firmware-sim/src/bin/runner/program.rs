//! `firmware-sim --block FILE --program FILE`: a G-code program run through the simulated
//! controller on a parameter block, every tick's f32 strut command compared with the f64
//! computation on the same model.

use hexcal_core::correction::{Stroke, StrutCorrection};
use hexcal_core::kinematics::forward;
use hexcal_core::{Hexapod, Pose, nominal};
use hexcal_firmware_sim::controller::SERVO_RATE_HZ;
use hexcal_firmware_sim::gcode::{Interpreter, Segment};
use hexcal_firmware_sim::interpolate::{pose_at, ticks};
use hexcal_firmware_sim::{BLOCK_LEN, Controller, ParameterBlock};

/// Largest program read, bytes.
const MAX_PROGRAM_BYTES: u64 = 16 << 20;

/// What a program run measured.
#[derive(Debug, Default)]
pub struct Report {
    /// Servo ticks run.
    pub ticks: u64,
    /// Program lines that moved.
    pub moves: usize,
    /// Largest |f32 − f64| commanded strut length, mm, and the line where it occurred.
    pub worst_length_mm: (f64, usize),
    /// Largest strut speed commanded, mm/s.
    pub fastest_mm_s: f64,
    /// Largest forward-kinematics iterations per tick after the first.
    pub worst_iterations: u32,
}

/// The run's settings.
pub struct Settings {
    /// Temperature drift of every strut from 20 °C, °C per minute (scripted sensors).
    pub drift_c_per_min: f64,
    /// Strut speed limit, mm/s.
    pub max_strut_speed_mm_s: f32,
}

fn read_limited(path: &str, limit: u64) -> Result<Vec<u8>, String> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(limit + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("{path}: {e}"))?;
    Ok(bytes)
}

/// The f64 model of a block: its f32 values widened (exactly).
fn widen(block: &ParameterBlock) -> Result<(Hexapod<f64>, StrutCorrection<f64>), String> {
    let p = block.hexapod.to_parameters().map(f64::from);
    let hex = Hexapod::from_parameters(&p, block.hexapod.assembly()).map_err(|e| format!("block in f64: {e}"))?;
    let c = &block.correction;
    let correction = StrutCorrection::new(
        c.expansion_per_c().map(f64::from),
        f64::from(c.reference_temperature_c()),
        c.sensor_offset_mm().map(f64::from),
        c.sensor_scale().map(f64::from),
        c.stroke().map(|s| Stroke { min_mm: f64::from(s.min_mm), max_mm: f64::from(s.max_mm) }),
    )
    .map_err(|e| format!("block correction in f64: {e}"))?;
    Ok((hex, correction))
}

fn xyzabc(pose: &Pose<f64>) -> [f64; 6] {
    let p = pose.position_mm();
    let (a, b, c) = pose.abc_rad();
    [p.x, p.y, p.z, a.to_degrees(), b.to_degrees(), c.to_degrees()]
}

/// Runs `program_path` on the block in `block_path`.
///
/// # Errors
/// A message naming the file and line: an unreadable or refused block, a program line
/// outside the subset, a controller fault (stroke, speed) with the line that caused it.
pub fn run(block_path: &str, program_path: &str, settings: &Settings) -> Result<Report, String> {
    let bytes = read_limited(block_path, BLOCK_LEN as u64)?;
    let block = ParameterBlock::decode(&bytes).map_err(|e| format!("{block_path}: {e}"))?;
    let (hex64, correction64) = widen(&block)?;
    let program = read_limited(program_path, MAX_PROGRAM_BYTES)?;
    if program.len() as u64 > MAX_PROGRAM_BYTES {
        return Err(format!("{program_path}: longer than {MAX_PROGRAM_BYTES} bytes"));
    }
    let text = String::from_utf8(program).map_err(|_| format!("{program_path}: not UTF-8 text"))?;
    // Home: where the initial lengths put the platform, from the built-in machine's home.
    let home64 = forward(&hex64, hex64.initial_lengths_mm(), &nominal::home_pose())
        .map_err(|e| format!("{block_path}: home pose: {e}"))?
        .pose;
    let home32 = forward(&block.hexapod, block.hexapod.initial_lengths_mm(), &nominal::home_pose())
        .map_err(|e| format!("{block_path}: home pose in f32: {e}"))?
        .pose;
    let mut controller: Controller<16> = Controller::new(home32);
    controller.load_parameters(&bytes).map_err(|e| format!("{block_path}: {e}"))?;
    controller.set_max_strut_speed(Some(settings.max_strut_speed_mm_s));
    let mut interpreter = Interpreter::new(xyzabc(&home64));
    let mut report = Report::default();
    let mut last_sensor: Option<[f32; 6]> = None;
    for (i, line_text) in text.lines().enumerate() {
        let line = i + 1;
        let seg = interpreter.read(line, line_text).map_err(|e| format!("{program_path}: {e}"))?;
        let Some(seg) = seg else { continue };
        if seg == Segment::End {
            break;
        }
        report.moves += 1;
        let n = ticks(&seg, SERVO_RATE_HZ);
        for k in 1..=n {
            let at = |e: String| format!("{program_path}: line {line}, tick {k} of {n}: {e}");
            let target32 = pose_at::<f32>(&seg, k, n).map_err(|e| at(e.to_string()))?;
            let target64 = pose_at::<f64>(&seg, k, n).map_err(|e| at(e.to_string()))?;
            let minutes = (report.ticks + 1) as f64 / f64::from(SERVO_RATE_HZ) / 60.0;
            let t64 = 20.0 + settings.drift_c_per_min * minutes;
            let temps32 = [t64 as f32; 6];
            controller.enqueue(target32).map_err(|_| at("command queue full".into()))?;
            let tick = controller.tick(&temps32, |cmd| cmd.sensor_mm).map_err(|e| at(e.to_string()))?;
            let reference =
                correction64.command(&hex64, &target64, &[f64::from(temps32[0]); 6]).map_err(|e| at(e.to_string()))?;
            for (l32, l64) in tick.command.lengths_mm.iter().zip(&reference.lengths_mm) {
                let d = (f64::from(*l32) - l64).abs();
                if d > report.worst_length_mm.0 {
                    report.worst_length_mm = (d, line);
                }
            }
            if let Some(last) = last_sensor {
                for (a, b) in tick.command.sensor_mm.iter().zip(&last) {
                    report.fastest_mm_s = report.fastest_mm_s.max(f64::from((a - b).abs()) * f64::from(SERVO_RATE_HZ));
                }
                report.worst_iterations = report.worst_iterations.max(tick.fk_iterations);
            }
            last_sensor = Some(tick.command.sensor_mm);
            report.ticks += 1;
        }
    }
    Ok(report)
}
