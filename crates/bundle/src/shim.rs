//! TEMPORARY stand-in for sharp_colour::Observer until the colour crate provides it.
use sharp_spectra::Grid;
pub struct Observer { pub name: String, pub grid: Grid, pub x_bar: Vec<f64>, pub y_bar: Vec<f64>, pub z_bar: Vec<f64> }
impl Observer {
    pub fn cie1931_2(grid: &Grid) -> Observer {
        let g = |mu: f64, s: f64| grid.wavelengths().iter().map(|l| (-(l - mu).powi(2) / (2.0 * s * s)).exp()).collect::<Vec<_>>();
        Observer { name: "cie1931-2".into(), grid: *grid, x_bar: g(600.0, 40.0), y_bar: g(555.0, 45.0), z_bar: g(450.0, 25.0) }
    }
}
