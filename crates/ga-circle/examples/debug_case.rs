//! Debug: scores of the truth and of what was found, one benchmark case.
use ga_circle::experiments::benchmark_options;
use ga_circle::synthetic::Benchmark;
use ga_circle::{circumference_fitness, detect, edge_gradients};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let set = Benchmark::from_name(&args[1]).unwrap();
    let i: usize = args[2].parse().unwrap();
    let case = set.case(i);
    let opts = benchmark_options(set).seed(i as u64);
    let (g, choice) = edge_gradients(&case.image, &opts).unwrap();
    let edges = g.threshold(choice.edge_threshold);
    for &(x, y, r) in &case.truth {
        println!(
            "truth {x} {y} {r}: fitness {:?}",
            circumference_fitness(&edges, x, y, r, 0, true)
        );
    }
    let d = detect(&case.image, &opts).unwrap();
    for c in &d.circles {
        println!("found {c:?}");
    }
    println!("edges {} {:?}", edges.len(), choice);
    if args.len() > 3 {
        case.image.save(&args[3]).unwrap();
        edges
            .to_image()
            .save(format!("{}.edges.png", args[3]))
            .unwrap();
    }
}
