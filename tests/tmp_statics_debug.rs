use spanfe::statics::{self, closed_form};
use spanfe::mesh::Mesh;
#[test]
fn debug_case() {
    let (l, m, g, ea) = (100.0f64, 1.5, 9.81, 2.0e9);
    for r in [0.02, 0.05] {
    let h = m * g * l / (8.0 * r);
    let text = format!("[conductor]\nlength = {l}\nmass_per_length = {m}\ntension = {h}\nflexural_rigidity = 0.0\naxial_rigidity = {ea}\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = {g}\n");
    let model = spanfe::model::Model::from_toml_str(&text, "t").unwrap();
    for n in [100, 200, 400, 800, 1600] {
        let st = statics::solve(&model, Mesh::uniform(l, n), &Default::default()).unwrap();
        let w0 = m * (1.0 + h / ea) * g;
        let (el, _) = closed_form::elastic_catenary(w0, l, h, ea);
        println!("r {r} n {n}: FE/elastic - 1 = {:.3e}, its {}", st.midspan_sag_m() / el - 1.0, st.iterations);
    }
    }
}
