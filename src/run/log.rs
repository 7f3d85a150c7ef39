//! Run logs in DualSPHysics's shape: `Run.out` (everything printed), `Run.csv` (one summary
//! line), and our `RunSteps.csv` (per-step Δt and PPE statistics, which WCSPH has no use for).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::isph::StageTimes;

/// Echoes lines to stdout (unless quiet) and to `Run.out`.
pub struct RunLog {
    out: BufWriter<File>,
    pub path: PathBuf,
    quiet: bool,
}

impl RunLog {
    pub fn create(dirout: &Path, quiet: bool) -> std::io::Result<RunLog> {
        let path = dirout.join("Run.out");
        Ok(RunLog {
            out: BufWriter::new(File::create(&path)?),
            path,
            quiet,
        })
    }

    pub fn line(&mut self, s: &str) {
        if !self.quiet {
            println!("{s}");
        }
        // Run.out is diagnostic: a failed write must not abort the simulation.
        let _ = writeln!(self.out, "{s}");
    }

    /// Writes to Run.out only (the console already shows the line).
    pub fn line_file_only(&mut self, s: &str) {
        let _ = writeln!(self.out, "{s}");
    }

    pub fn flush(&mut self) {
        let _ = self.out.flush();
    }
}

/// Integers with DualSPHysics's `,` thousands separator.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (k, c) in s.chars().enumerate() {
        if k > 0 && (s.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Per-step statistics file.
pub struct StepsCsv {
    out: BufWriter<File>,
}

impl StepsCsv {
    pub fn create(dirout: &Path) -> std::io::Result<StepsCsv> {
        let mut out = BufWriter::new(File::create(dirout.join("RunSteps.csv"))?);
        writeln!(
            out,
            "Step;Time [s];Dt [s];PpeIters;PpeResidual;FreeSurface;MaxSpeed [m/s];StepRuntime [s];\
             Neighbours [s];Sweeps [s];Assemble [s];Solve [s];Correct [s];Shift [s];\
             TruncatedPeaks"
        )?;
        Ok(StepsCsv { out })
    }

    #[allow(clippy::too_many_arguments)]
    pub fn row(
        &mut self,
        step: u64,
        time: f64,
        dt: f64,
        iters: usize,
        res: f64,
        nfs: usize,
        peaks: usize,
        umax: f64,
        secs: f64,
        st: &StageTimes,
    ) {
        let _ = writeln!(
            self.out,
            "{step};{time:.9};{dt:.6e};{iters};{res:.3e};{nfs};{umax:.6};{secs:.6};\
             {:.6};{:.6};{:.6};{:.6};{:.6};{:.6};{peaks}",
            st.neighbours, st.sweeps, st.assemble, st.solve, st.correct, st.shift
        );
    }

    pub fn flush(&mut self) {
        let _ = self.out.flush();
    }
}

/// Writes `Run.csv`: DualSPHysics's header and one data line.
#[allow(clippy::too_many_arguments)]
pub fn write_run_csv(
    dirout: &Path,
    run_name: &str,
    version: &str,
    date: &str,
    np: u64,
    tsim: f64,
    ttotal: f64,
    steps: u64,
    phys_time: f64,
    last_part: u32,
    parts_out: u64,
    hardware: &str,
    config: &str,
    nbound: u64,
    nfixed: u64,
    dp: f64,
    h: f64,
) -> std::io::Result<()> {
    let mut f = BufWriter::new(File::create(dirout.join("Run.csv"))?);
    writeln!(
        f,
        "#RunName;Rcode-VersionInfo;DateTime;Np;TSimul;TSeg;TTotal;MemCpu;MemGpu;MemGpuCells;Steps;GPIPS;PhysicalTime;PartFiles;PartsOut;MaxParticles;MaxCells;Hardware;RunMode;Configuration;Nbound;Nfixed;Dp;H;PartsOutRho;PartsOutVel"
    )?;
    let tseg = if phys_time > 0.0 {
        tsim / phys_time
    } else {
        0.0
    };
    writeln!(
        f,
        "{run_name};{version};{date};{};{tsim:.3};{tseg:.3};{ttotal:.3};0;0;0;{};;{phys_time:.6};{last_part};{};{};0;{hardware};Cells2h - ISPH;{config};{};{};{dp};{h};0;0",
        thousands(np),
        thousands(steps),
        thousands(parts_out),
        thousands(np),
        thousands(nbound),
        thousands(nfixed),
    )?;
    f.flush()
}

#[cfg(test)]
mod tests {
    #[test]
    fn thousands_separator() {
        assert_eq!(super::thousands(0), "0");
        assert_eq!(super::thousands(999), "999");
        assert_eq!(super::thousands(1000), "1,000");
        assert_eq!(super::thousands(2669), "2,669");
        assert_eq!(super::thousands(1234567), "1,234,567");
    }
}
