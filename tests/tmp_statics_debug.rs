use spanfe::mesh::Mesh;
use spanfe::statics;
#[test]
fn debug_case() {
    let (l, m, g) = (100.0f64, 1.5, 9.81);
    let r = 0.05;
    let h = m * g * l / (8.0 * r);
    let ea = 1e7 * h;
    let text = format!("[conductor]\nlength = {l}\nmass_per_length = {m}\ntension = {h}\nflexural_rigidity = 0.0\naxial_rigidity = {ea}\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = {g}\n");
    let model = spanfe::model::Model::from_toml_str(&text, "t").unwrap();
    let mut s = statics::StaticSettings::default();
    s.max_step_cuts = 0;
    match statics::solve(&model, Mesh::uniform(l, 400), &s) {
        Ok(st) => {
            for h in &st.history {
                println!("{:?}", h);
            }
        }
        Err(e) => println!("{e}"),
    }
}
