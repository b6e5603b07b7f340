//! The five steps of one trial's import (see the [module docs](super)),
//! one function each: [`read`], [`time_axes`], [`to_world`], [`resample`]
//! and [`velocities`]; [`Plan`] says which column of which file feeds which
//! signal.

use std::path::{Path, PathBuf};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::filter;
use super::mapping::{ForceFrame, Mapping, QuatOrder};
use super::table::{self, BeepColumn, Table, Wanted};
use super::{Beep, ResolvedMeta};
use crate::{Error, Result};
use recording::{HandleSignals, TraySignals};

/// A column of one part: `part` indexes the trial's files, `slot` the
/// part's wanted columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Col {
    pub part: usize,
    pub slot: usize,
}

/// Which column of which part feeds which signal.
#[derive(Debug, Default)]
pub(crate) struct Plan {
    /// Per part: the columns to read.
    pub wanted: Vec<Vec<Wanted>>,
    /// Per part: its time column, if any.
    pub time: Vec<Option<Col>>,
    /// The beep column's part and how to read it.
    pub beep: Option<(usize, BeepColumn)>,
    pub force: [[Option<Col>; 3]; 2],
    pub position: [Option<[Col; 3]>; 2],
    pub velocity: [Option<[Col; 3]>; 2],
    pub tray_pos: Option<[Col; 3]>,
    /// Always in w, x, y, z order (whatever the file's order).
    pub tray_q: Option<[Col; 4]>,
    pub imu: Option<([Col; 3], [Col; 3])>,
    pub extra: Vec<Col>,
}

impl Plan {
    /// The plan of `mapping` for a trial whose metadata is `meta`.
    pub fn new(mapping: &Mapping, meta: &ResolvedMeta) -> Result<Plan> {
        let f = &mapping.file;
        let n_parts = f.part.len().max(1);
        let mut plan = Plan {
            wanted: vec![Vec::new(); n_parts],
            time: vec![None; n_parts],
            ..Plan::default()
        };
        for p in 0..n_parts {
            let part = (!f.part.is_empty()).then_some(p);
            if let (Some(c), _) = mapping.part_time(part) {
                let key = match part {
                    Some(i) => format!("[[part]] {} column", f.part[i].name),
                    None => "[time] column".into(),
                };
                plan.time[p] = Some(plan.push(p, key, c.to_string()));
            }
        }
        let axes = ["x", "y", "z"];
        for (k, pc) in f.partner.iter().enumerate() {
            for (i, ax) in axes.iter().enumerate() {
                let key = format!("[[partner]] {} force[{i}] ({ax})", k + 1);
                plan.force[k][i] = Some(plan.add(mapping, key, &pc.force[i])?);
            }
            if let Some(p) = &pc.position {
                plan.position[k] =
                    Some(plan.add3(mapping, &format!("[[partner]] {} position", k + 1), p)?);
            }
            if let Some(v) = &pc.velocity {
                plan.velocity[k] =
                    Some(plan.add3(mapping, &format!("[[partner]] {} velocity", k + 1), v)?);
            }
        }
        if let Some(t) = &f.tray {
            let pos = plan.add3(mapping, "[tray] position", &t.position)?;
            let (names, order): ([&str; 4], [usize; 4]) = match t.orientation_order {
                QuatOrder::Wxyz => (["w", "x", "y", "z"], [0, 1, 2, 3]),
                QuatOrder::Xyzw => (["x", "y", "z", "w"], [3, 0, 1, 2]),
            };
            let mut cols = Vec::with_capacity(4);
            for (i, name) in names.iter().enumerate() {
                let key = format!("[tray] orientation[{i}] ({name})");
                cols.push(plan.add(mapping, key, &t.orientation[i])?);
            }
            let q = order.map(|i| cols[i]);
            if q.iter().chain(&pos).any(|c| c.part != pos[0].part) {
                return Err(Error::format(
                    &mapping.path,
                    "[tray]: `position` and `orientation` must come from one part (one capture stream)",
                ));
            }
            plan.tray_pos = Some(pos);
            plan.tray_q = Some(q);
            if let (Some(a), Some(g)) = (&t.imu_accel, &t.imu_gyro) {
                plan.imu = Some((
                    plan.add3(mapping, "[tray] imu_accel", a)?,
                    plan.add3(mapping, "[tray] imu_gyro", g)?,
                ));
            }
        }
        for x in &f.extra {
            let c = plan.add(mapping, format!("[[extra]] {}", x.name), &x.column)?;
            plan.extra.push(c);
        }
        let beep = match (&mapping.beep, meta.beep_time) {
            (Beep::Flag { column, threshold }, None) => {
                let (p, name) = resolve(mapping, column, "[beep] column")?;
                Some((
                    p,
                    BeepColumn::Flag {
                        name,
                        threshold: *threshold,
                    },
                ))
            }
            (Beep::Marker { column, marker }, None) => {
                let (p, name) = resolve(mapping, column, "[beep] column")?;
                Some((
                    p,
                    BeepColumn::Marker {
                        name,
                        marker: marker.clone(),
                    },
                ))
            }
            _ => None,
        };
        plan.beep = beep;
        Ok(plan)
    }

    fn push(&mut self, part: usize, key: String, name: String) -> Col {
        let slot = self.wanted[part].len();
        self.wanted[part].push(Wanted { key, name });
        Col { part, slot }
    }

    fn add(&mut self, mapping: &Mapping, key: String, name: &str) -> Result<Col> {
        let (part, name) = resolve(mapping, name, &key)?;
        Ok(self.push(part, key, name))
    }

    fn add3(&mut self, mapping: &Mapping, key: &str, names: &[String; 3]) -> Result<[Col; 3]> {
        let axes = ["x", "y", "z"];
        let mut out = [Col { part: 0, slot: 0 }; 3];
        for i in 0..3 {
            out[i] = self.add(mapping, format!("{key}[{i}] ({})", axes[i]), &names[i])?;
        }
        Ok(out)
    }
}

/// The part and column of a mapping's column name: `part:column` with
/// `[[part]]`s, the name itself without.
fn resolve(mapping: &Mapping, name: &str, key: &str) -> Result<(usize, String)> {
    let parts = &mapping.file.part;
    if parts.is_empty() {
        return Ok((0, name.to_string()));
    }
    if let Some((p, col)) = name.split_once(':') {
        if let Some(i) = parts.iter().position(|q| q.name == p) {
            return Ok((i, col.to_string()));
        }
    }
    let names: Vec<&str> = parts.iter().map(|p| p.name.as_str()).collect();
    Err(Error::format(
        &mapping.path,
        format!(
            "mapping key `{key}` = `{name}`: with [[part]]s a column is named `part:column` \
             (parts: {})",
            names.join(", ")
        ),
    ))
}

/// Step 1: reads every part's file (the needed columns, the beep).
pub(crate) fn read(mapping: &Mapping, files: &[PathBuf], plan: &Plan) -> Result<Vec<Table>> {
    let f = &mapping.file;
    let mut out = Vec::with_capacity(files.len());
    for (p, path) in files.iter().enumerate() {
        let beep = plan
            .beep
            .as_ref()
            .filter(|(bp, _)| *bp == p)
            .map(|(_, b)| b);
        let table = table::read(
            path,
            f.csv.delimiter as u8,
            f.csv.comment.map(|c| c as u8),
            &plan.wanted[p],
            beep,
        )?;
        let n = table.lines.len();
        if n < 3 {
            return Err(Error::format(
                path,
                format!(
                    "only {n} data row(s) (to line {}); a trial needs at least 3",
                    table.lines[n - 1]
                ),
            ));
        }
        out.push(table);
    }
    Ok(out)
}

/// One part's time axis: seconds from the trial's start (the latest first
/// sample of all parts), and its source rate.
#[derive(Debug, Clone)]
pub(crate) struct Clock {
    pub t: Vec<f64>,
    pub fs: f64,
}

/// Step 2: the time axis of every part (checked: strictly increasing, the
/// rate as stated, no gaps), shifted so the trial starts at 0 where every
/// part has started; and the end of the span all parts cover.
pub(crate) fn time_axes(
    mapping: &Mapping,
    files: &[PathBuf],
    plan: &Plan,
    tables: &[Table],
) -> Result<(Vec<Clock>, f64)> {
    let f = &mapping.file;
    let tf = f.time.unit.factor();
    let mut clocks = Vec::with_capacity(tables.len());
    // Each part's first time on the shared clock (0 for rows at a rate).
    let mut starts = vec![0.0; tables.len()];
    for (p, table) in tables.iter().enumerate() {
        let path = &files[p];
        let n = table.lines.len();
        let part = (!f.part.is_empty()).then_some(p);
        let (column, rate) = mapping.part_time(part);
        let Some(col) = plan.time[p] else {
            // Rows at a known rate (checked by the mapping).
            let fs = rate.unwrap_or(1.0);
            clocks.push(Clock {
                t: (0..n).map(|i| i as f64 / fs).collect(),
                fs,
            });
            continue;
        };
        let tcol = column.unwrap_or_default();
        let raw = &table.cols[col.slot];
        // From the part's first sample in the file's unit, then to seconds
        // (`start` puts the parts on one clock below).
        let t: Vec<f64> = raw.iter().map(|&v| (v - raw[0]) * tf).collect();
        starts[p] = raw[0] * tf;
        for i in 1..n {
            if t[i] <= t[i - 1] {
                let what = if t[i] == t[i - 1] {
                    "repeats"
                } else {
                    "goes backwards"
                };
                return Err(Error::format(
                    path,
                    format!(
                        "line {}, column `{tcol}`: time {what} ({} at line {} then {} here)",
                        table.lines[i],
                        raw[i - 1],
                        table.lines[i - 1],
                        raw[i]
                    ),
                ));
            }
        }
        let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        let median = steps[steps.len() / 2];
        let period = match rate {
            Some(fs) => {
                let p = 1.0 / fs;
                if ((median - p) / p).abs() > 0.05 {
                    return Err(Error::format(
                        path,
                        format!(
                            "column `{tcol}`: the median time step is {median:.6} s ({:.3} Hz) but the stated source_rate_hz = {fs}",
                            1.0 / median
                        ),
                    ));
                }
                p
            }
            None => median,
        };
        let max_gap = f.time.max_gap_periods;
        for i in 1..n {
            let dt = t[i] - t[i - 1];
            if dt > max_gap * period {
                return Err(Error::format(
                    path,
                    format!(
                        "line {}, column `{tcol}`: gap of {dt:.6} s after line {} ({:.1} sample periods of {period:.6} s; [time] max_gap_periods = {max_gap})",
                        table.lines[i],
                        table.lines[i - 1],
                        dt / period
                    ),
                ));
            }
        }
        clocks.push(Clock {
            t,
            fs: 1.0 / period,
        });
    }
    // Joined on one clock: the trial starts when every part has started
    // (one part: at its first sample, with no arithmetic on its times).
    let t0 = starts.iter().copied().fold(f64::MIN, f64::max);
    for (c, &s) in clocks.iter_mut().zip(&starts) {
        if s != t0 {
            let shift = s - t0;
            for v in &mut c.t {
                *v += shift;
            }
        }
    }
    let t_end = clocks
        .iter()
        .map(|c| c.t[c.t.len() - 1])
        .fold(f64::MAX, f64::min);
    if clocks.len() > 1 && t_end <= 0.0 {
        return Err(Error::format(
            &files[0],
            "the trial's files do not overlap in time (each part's span ends before another starts)",
        ));
    }
    Ok((clocks, t_end))
}

/// A signal at its part's source rate.
#[derive(Debug, Clone)]
pub(crate) struct Channel {
    pub part: usize,
    pub data: Vec<f64>,
}

/// Where each signal's channels are in the list of [`to_world`].
#[derive(Debug, Default)]
pub(crate) struct Slots {
    /// Per partner: force, position, velocity (None: derive).
    pub handle: [[Option<usize>; 3]; 2],
    pub tray: Option<usize>,
    pub imu: Option<usize>,
    pub extra: Vec<usize>,
}

/// The tray orientation (world frame) at each sample of its part, and
/// checks it: unit length within 5 %, level at the first sample.
fn tray_orientation(
    mapping: &Mapping,
    files: &[PathBuf],
    tables: &[Table],
    q: &[Col; 4],
) -> Result<Vec<UnitQuaternion<f64>>> {
    let table = &tables[q[0].part];
    let path = &files[q[0].part];
    let qf = mapping.frame_quaternion();
    let t = mapping.file.tray.as_ref();
    let names = t.map_or(String::new(), |t| t.orientation.join(", "));
    let order = t.map_or(QuatOrder::Wxyz, |t| t.orientation_order);
    let mut out: Vec<UnitQuaternion<f64>> = Vec::with_capacity(table.lines.len());
    for i in 0..table.lines.len() {
        let v = q.map(|c| table.cols[c.slot][i]);
        let raw = Quaternion::new(v[0], v[1], v[2], v[3]);
        let norm = raw.norm();
        if (norm - 1.0).abs() > 0.05 {
            return Err(Error::format(
                path,
                format!(
                    "line {}, columns {names} ([tray] orientation): quaternion has length {norm:.4}; expected a unit quaternion ({})",
                    table.lines[i],
                    match order {
                        QuatOrder::Wxyz => "w, x, y, z",
                        QuatOrder::Xyzw => "x, y, z, w",
                    }
                ),
            ));
        }
        let mut qw = qf * UnitQuaternion::from_quaternion(raw);
        if let Some(prev) = out.last() {
            if qw.coords.dot(&prev.coords) < 0.0 {
                qw = UnitQuaternion::new_unchecked(-qw.into_inner());
            }
        }
        out.push(qw);
    }
    // A tray at rest is level: its body z axis points up in the world. A
    // quaternion read in the wrong order (x, y, z, w as w, x, y, z), or a
    // wrong [frame], tilts it (not always: a wrong order with a small yaw
    // looks level, turned by 180°).
    let up = out[0] * Vector3::z();
    let tilt = up.z.clamp(-1.0, 1.0).acos().to_degrees();
    if tilt > 60.0 {
        return Err(Error::format(
            path,
            format!(
                "line {}, columns {names} ([tray] orientation): at the first sample the tray's \
                 body z axis is {tilt:.0}° from the world's up axis, but a tray at rest is level; \
                 check `[tray] orientation_order` (\"xyzw\" for x, y, z, w columns) and `[frame]`",
                table.lines[0]
            ),
        ));
    }
    Ok(out)
}

/// `q` (at times `from`) at times `to`: normalised linear interpolation of
/// the components (signs already continuous).
fn quat_at(q: &[UnitQuaternion<f64>], from: &[f64], to: &[f64]) -> Vec<UnitQuaternion<f64>> {
    let comps: Vec<Vec<f64>> = (0..4)
        .map(|c| {
            let x: Vec<f64> = q.iter().map(|q| q.coords[c]).collect();
            filter::resample_linear(from, &x, to)
        })
        .collect();
    (0..to.len())
        .map(|i| {
            UnitQuaternion::from_quaternion(Quaternion::new(
                comps[3][i],
                comps[0][i],
                comps[1][i],
                comps[2][i],
            ))
        })
        .collect()
}

/// Step 3: every signal in SI units and the world frame (z up), at its
/// part's source rate.
pub(crate) fn to_world(
    mapping: &Mapping,
    files: &[PathBuf],
    plan: &Plan,
    tables: &[Table],
    clocks: &[Clock],
) -> Result<(Vec<Channel>, Slots)> {
    let f = &mapping.file;
    let frame = mapping.frame_rotation;
    let trans = Vector3::from(mapping.frame_translation);
    let col3 = |c: &[Col; 3], factor: f64| -> Vec<Vector3<f64>> {
        let t = &tables[c[0].part];
        (0..t.lines.len())
            .map(|i| {
                Vector3::new(
                    t.cols[c[0].slot][i],
                    t.cols[c[1].slot][i],
                    t.cols[c[2].slot][i],
                ) * factor
            })
            .collect()
    };
    let same_part = |c: &[Col; 3], what: &str| -> Result<()> {
        if c.iter().any(|x| x.part != c[0].part) {
            return Err(Error::format(
                &mapping.path,
                format!("{what}: the x, y, z columns must come from one part"),
            ));
        }
        Ok(())
    };
    let tray_q = match &plan.tray_q {
        Some(q) => Some((q[0].part, tray_orientation(mapping, files, tables, q)?)),
        None => None,
    };
    let tray_pos = plan.tray_pos.as_ref().map(|c| {
        col3(c, f.units.position.factor())
            .into_iter()
            .map(|v| frame * v + trans)
            .collect::<Vec<_>>()
    });
    let mut chans: Vec<Channel> = Vec::new();
    let push3 = |chans: &mut Vec<Channel>, part: usize, series: &[Vector3<f64>]| -> usize {
        let at = chans.len();
        for a in 0..3 {
            chans.push(Channel {
                part,
                data: series.iter().map(|v| v[a]).collect(),
            });
        }
        at
    };
    let mut slots = Slots::default();
    for k in 0..2 {
        let p = &f.partner[k];
        let fc = plan.force[k].map(|c| c.expect("planned"));
        same_part(&fc, &format!("[[partner]] {} force", k + 1))?;
        let part = fc[0].part;
        let rf = mapping.force_rotation[k];
        let raw = col3(&fc, f.units.force.factor());
        let force: Vec<Vector3<f64>> = match (p.force_frame, &tray_q) {
            (ForceFrame::Tray, Some((qp, q))) => {
                let q_here = if *qp == part {
                    q.clone()
                } else {
                    quat_at(q, &clocks[*qp].t, &clocks[part].t)
                };
                raw.iter().zip(&q_here).map(|(v, q)| q * (rf * v)).collect()
            }
            _ => raw.iter().map(|v| rf * v).collect(),
        };
        slots.handle[k][0] = Some(push3(&mut chans, part, &force));
        slots.handle[k][1] = Some(match (&plan.position[k], p.handle_offset) {
            (Some(c), _) => {
                same_part(c, &format!("[[partner]] {} position", k + 1))?;
                let pos: Vec<Vector3<f64>> = col3(c, f.units.position.factor())
                    .into_iter()
                    .map(|v| frame * v + trans)
                    .collect();
                push3(&mut chans, c[0].part, &pos)
            }
            (None, Some(o)) => {
                let (Some((qp, q)), Some(tp)) = (&tray_q, &tray_pos) else {
                    unreachable!("the mapping checks that handle_offset has a [tray]");
                };
                let o = Vector3::from(o);
                let pos: Vec<Vector3<f64>> = tp.iter().zip(q).map(|(c, q)| c + q * o).collect();
                push3(&mut chans, *qp, &pos)
            }
            (None, None) => unreachable!("the mapping checks that a partner has a position"),
        });
        slots.handle[k][2] = match &plan.velocity[k] {
            Some(c) => {
                same_part(c, &format!("[[partner]] {} velocity", k + 1))?;
                let vel: Vec<Vector3<f64>> = col3(c, f.units.velocity.factor())
                    .into_iter()
                    .map(|v| frame * v)
                    .collect();
                Some(push3(&mut chans, c[0].part, &vel))
            }
            None => None,
        };
    }
    if let (Some((qp, q)), Some(tp)) = (&tray_q, &tray_pos) {
        let at = push3(&mut chans, *qp, tp);
        // nalgebra stores quaternion coords as [i, j, k, w]; we keep w, x, y, z
        for c in [3usize, 0, 1, 2] {
            chans.push(Channel {
                part: *qp,
                data: q.iter().map(|q| q.coords[c]).collect(),
            });
        }
        slots.tray = Some(at);
        if let Some((a, g)) = &plan.imu {
            same_part(a, "[tray] imu_accel")?;
            same_part(g, "[tray] imu_gyro")?;
            let at = push3(&mut chans, a[0].part, &col3(a, f.units.imu_accel.factor()));
            push3(&mut chans, g[0].part, &col3(g, f.units.imu_gyro.factor()));
            slots.imu = Some(at);
        }
    }
    for (x, c) in f.extra.iter().zip(&plan.extra) {
        slots.extra.push(chans.len());
        chans.push(Channel {
            part: c.part,
            data: tables[c.part].cols[c.slot]
                .iter()
                .map(|v| v * x.scale)
                .collect(),
        });
    }
    Ok((chans, slots))
}

/// Step 4: anti-alias (when downsampling) and linear interpolation of every
/// channel onto the grid `k / rate` up to `t_end`.
pub(crate) fn resample(
    mapping: &Mapping,
    path: &Path,
    clocks: &[Clock],
    chans: &[Channel],
    t_end: f64,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let fs_out = mapping.file.output.sample_rate_hz;
    let samples = t_end * fs_out;
    if samples.is_nan() || samples >= 1e9 {
        return Err(Error::format(
            path,
            format!("the recording lasts {t_end} s: more than 10^9 samples at {fs_out} Hz"),
        ));
    }
    let n_out = (samples + 1e-9).floor() as usize + 1;
    if n_out < 3 {
        return Err(Error::format(
            path,
            format!("the recording lasts {t_end} s, less than 3 output samples at {fs_out} Hz"),
        ));
    }
    let grid: Vec<f64> = (0..n_out).map(|k| k as f64 / fs_out).collect();
    let aa: Vec<Option<filter::AntiAlias>> = clocks
        .iter()
        .map(|c| filter::AntiAlias::new(c.fs, fs_out * (1.0 + 1e-9)))
        .collect();
    let out = chans
        .iter()
        .map(|c| {
            let data = match &aa[c.part] {
                Some(aa) => aa.apply(&c.data),
                None => c.data.clone(),
            };
            filter::resample_linear(&clocks[c.part].t, &data, &grid)
        })
        .collect();
    Ok((grid, out))
}

/// Step 5: the handles (velocity derived from the resampled positions by
/// the motion-capture filter where the mapping gives no velocity columns)
/// and the tray.
pub(crate) fn velocities(
    mapping: &Mapping,
    grid: &[f64],
    out: &[Vec<f64>],
    slots: &Slots,
) -> ([HandleSignals; 2], Option<TraySignals>) {
    let fs_out = mapping.file.output.sample_rate_hz;
    let n = grid.len();
    let v3 = |c: usize| -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| [out[c][i], out[c + 1][i], out[c + 2][i]])
            .collect()
    };
    let handle = |k: usize| {
        let [fs, ps, vs] = slots.handle[k];
        let (fs, ps) = (fs.expect("force"), ps.expect("position"));
        let velocity = match vs {
            Some(vs) => v3(vs),
            None => {
                // the motion-capture velocity model, at the dataset rate as
                // the simulator's rig derives it
                let comps: Vec<Vec<f64>> = (0..3)
                    .map(|a| {
                        filter::mocap_velocity(
                            grid,
                            &out[ps + a],
                            fs_out,
                            &mapping.file.velocity_filter,
                        )
                    })
                    .collect();
                (0..n)
                    .map(|i| [comps[0][i], comps[1][i], comps[2][i]])
                    .collect()
            }
        };
        HandleSignals {
            force: v3(fs),
            position: v3(ps),
            velocity,
        }
    };
    let tray = slots.tray.map(|at| {
        let orientation = (0..n)
            .map(|i| {
                let q = [
                    out[at + 3][i],
                    out[at + 4][i],
                    out[at + 5][i],
                    out[at + 6][i],
                ];
                let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                q.map(|v| v / norm)
            })
            .collect();
        let (imu_accel, imu_gyro) = match slots.imu {
            Some(i) => (v3(i), v3(i + 3)),
            None => (Vec::new(), Vec::new()),
        };
        TraySignals {
            position: v3(at),
            orientation,
            imu_accel,
            imu_gyro,
        }
    });
    ([handle(0), handle(1)], tray)
}
