//! Trajectory frames in extended XYZ (the format of ASE and OVITO): per frame a line with the number of
//! particles, a comment line of `key=value` pairs (`Lattice`, `Properties`, `pbc`, `Time`, `Interval`), and one
//! line per particle: `species x y z vx vy vz radius`.
//!
//! The box is the periodic square `[0, L)^2` in the plane `z = 0`: `Lattice="L 0 0 0 L 0 0 0 1"`, `pbc="T T F"`.
//! The immobile intruders come first (species `intruder`, velocity 0, their radius), then the disks (species
//! `disk`, positions folded into the box). Units: lengths in `r`, velocities in `sqrt(T_0/m)`, time in
//! `r sqrt(m/T_0)` (docs/md-engine.md).

use std::io::Write;

/// One frame of a 2D system.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Box side `L` (r).
    pub box_side: f64,
    /// Simulation time of the frame (`r sqrt(m/T_0)`).
    pub time: f64,
    /// Number of intervals measured when the frame was taken.
    pub interval: usize,
    /// Intruders: centre and radius (r).
    pub intruders: &'a [([f64; 2], f64)],
    /// Disks: position and velocity.
    pub disks: &'a [([f64; 2], [f64; 2])],
    /// Radius of the disks (r).
    pub disk_radius: f64,
}

/// The `Properties` declaration of every frame.
pub const PROPERTIES: &str = "species:S:1:pos:R:3:velo:R:3:radius:R:1";

/// Whether `head`, the first bytes of a file, starts as the trajectories of [`write_frame`] do: a line with
/// the particle count, then the comment line `Lattice="L 0 0 0 L 0 0 0 1" Properties=... pbc="T T F" Time=...`.
pub fn starts_like_a_trajectory(head: &[u8]) -> bool {
    let text = String::from_utf8_lossy(head);
    let mut lines = text.split('\n');
    let (Some(count), Some(comment)) = (lines.next(), lines.next()) else {
        return false;
    };
    let Some(rest) = comment.strip_prefix("Lattice=\"") else {
        return false;
    };
    let Some((lattice, after)) = rest.split_once("\" ") else {
        return false;
    };
    let cells: Vec<&str> = lattice.split(' ').collect();
    !count.is_empty()
        && count.bytes().all(|b| b.is_ascii_digit())
        && cells.len() == 9
        && cells[0] == cells[4]
        && cells[1..4].iter().chain(&cells[5..8]).all(|c| *c == "0")
        && cells[8] == "1"
        && after.starts_with(&format!("Properties={PROPERTIES} pbc=\"T T F\" Time="))
}

/// The trajectories of [`write_frame`], as the output-file checks recognise them
/// ([`crate::io::folder::check_output_file`]).
pub const TRAJECTORY: crate::io::folder::FileKind = crate::io::folder::FileKind {
    starts: starts_like_a_trajectory,
    start: "as grancasimir's extended-XYZ trajectories do: a particle count, then `Lattice=\"L 0 0 0 L 0 0 0 1\" \
            Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 pbc=\"T T F\" Time=...`",
};

/// Write `frame` to `out`.
///
/// # Errors
/// The writer's error.
pub fn write_frame(out: &mut impl Write, frame: &Frame<'_>) -> std::io::Result<()> {
    let l = frame.box_side;
    writeln!(out, "{}", frame.intruders.len() + frame.disks.len())?;
    writeln!(
        out,
        "Lattice=\"{l} 0 0 0 {l} 0 0 0 1\" Properties={PROPERTIES} pbc=\"T T F\" Time={} Interval={}",
        frame.time, frame.interval
    )?;
    for (c, radius) in frame.intruders {
        writeln!(out, "intruder {} {} 0 0 0 0 {radius}", c[0], c[1])?;
    }
    for (p, v) in frame.disks {
        writeln!(
            out,
            "disk {} {} 0 {} {} 0 {}",
            p[0], p[1], v[0], v[1], frame.disk_radius
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_has_the_count_the_header_and_one_line_per_particle() {
        let mut text = Vec::new();
        write_frame(
            &mut text,
            &Frame {
                box_side: 40.0,
                time: 1.5,
                interval: 3,
                intruders: &[([10.0, 20.0], 4.0)],
                disks: &[([1.0, 2.0], [0.5, -0.25])],
                disk_radius: 1.0,
            },
        )
        .unwrap();
        let text = String::from_utf8(text).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "2");
        assert!(lines[1].starts_with("Lattice=\"40 0 0 0 40 0 0 0 1\" Properties="));
        assert!(lines[1].ends_with("Time=1.5 Interval=3"));
        assert_eq!(lines[2], "intruder 10 20 0 0 0 0 4");
        assert_eq!(lines[3], "disk 1 2 0 0.5 -0.25 0 1");
        assert!(starts_like_a_trajectory(text.as_bytes()));
        // Its first two lines are enough (the output-file checks read the first bytes only).
        assert!(starts_like_a_trajectory(
            &text.as_bytes()[..text.find("intruder").unwrap()]
        ));
    }

    #[test]
    fn only_the_files_of_write_frame_start_like_a_trajectory() {
        for other in [
            "",
            "my precious notes\n",
            "{\n  \"version\": \"0.1.0\"\n}\n",
            "# grancasimir 0.1.0 md, seed 1\n",
            "2\nLattice=\"40 0 0 0 40 0 0 0 1\" Properties=species:S:1:pos:R:3 pbc=\"T T F\"\n",
            "2\nLattice=\"40 0 0 0 30 0 0 0 1\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 pbc=\"T T F\" Time=0\n",
            "x2\nLattice=\"40 0 0 0 40 0 0 0 1\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 pbc=\"T T F\" Time=0\n",
        ] {
            assert!(!starts_like_a_trajectory(other.as_bytes()), "{other}");
        }
    }
}
