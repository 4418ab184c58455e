// Temporary: rough timing of one figure (deleted after measuring).
use std::path::PathBuf;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let input = PathBuf::from(&args[1]);
    let output = PathBuf::from(&args[2]);
    let what = args.get(3).cloned();
    let size = match (args.get(4), args.get(5)) {
        (Some(w), Some(h)) => (w.parse().unwrap(), h.parse().unwrap()),
        _ => bitbounce_plot::DEFAULT_SIZE,
    };
    let runs: usize = args.get(6).map_or(7, |n| n.parse().unwrap());
    let options = bitbounce_plot::PlotOptions { what, size, ..Default::default() };
    let mut times = Vec::new();
    for _ in 0..runs {
        let start = Instant::now();
        bitbounce_plot::plot(std::slice::from_ref(&input), &output, &options).unwrap();
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    println!("{}: median {:.1} ms, min {:.1} ms", output.display(), times[runs / 2], times[0]);
}
