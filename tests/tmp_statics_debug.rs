use spanfe::model::Model;
use spanfe::statics;
use spanfe::modal::{self, Request, Settings};
use spanfe::banded::{BandMatrix, BandLdl};
use std::time::Instant;
#[test]
fn debug_drake() {
    let mg = Model::from_file(std::path::Path::new("/tmp/sfst/drake-g.toml")).unwrap();
    let mut mt = mg.clone(); mt.gravity = None;
    let choice = spanfe::mesh::choose(&mg, 150.0);
    let band = Request::Band { lo_hz: 3.0, hi_hz: 150.0 };
    for rep in 0..2 {
        let t0 = Instant::now();
        let st = statics::solve(&mg, choice.mesh.clone(), &Default::default()).unwrap();
        let t1 = Instant::now();
        let (sys, _) = statics::prestressed_system(&mg, choice.mesh.clone()).unwrap();
        let t2 = Instant::now();
        let sp = modal::solve(&sys, band, &Settings::default()).unwrap();
        let t3 = Instant::now();
        let taut = spanfe::assembly::System::assemble(&mt, choice.mesh.clone());
        let t4 = Instant::now();
        let spt = modal::solve(&taut, band, &Settings::default()).unwrap();
        let t5 = Instant::now();
        let sigma = modal::lambda_of_hz(75.0);
        let mut tf = [0.0; 2];
        for (i, s) in [&sys, &taut].iter().enumerate() {
            let a = Instant::now();
            for _ in 0..10 { let b = BandMatrix::from_terms(s.k.pattern(), &[(&s.k, 1.0), (&s.m, -sigma)]); let _ = BandLdl::factor(b).unwrap(); }
            tf[i] = a.elapsed().as_secs_f64() / 10.0;
        }
        println!("rep {rep}: static {:.3}s (its {}), static+assemble {:.3}s, prestressed solve {:.3}s ({} modes, {} slices), taut assemble {:.3}s solve {:.3}s ({} modes, {} slices); factor pre {:.4}s taut {:.4}s; iters {}",
            (t1-t0).as_secs_f64(), st.iterations, (t2-t1).as_secs_f64(), (t3-t2).as_secs_f64(), sp.modes.len(), sp.slices, (t4-t3).as_secs_f64(), (t5-t4).as_secs_f64(), spt.modes.len(), spt.slices, tf[0], tf[1], st.iterations);
    }
}
