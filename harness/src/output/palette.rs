//! One colour per vehicle, the same in every plot of a run and in its replay: vehicle k (rows
//! counted as in `timeseries.csv`, virtual vehicles after the controlled ones) is drawn in
//! `VEHICLE_COLORS[k % 10]`. The ten are Tableau's categorical colours, told apart by most
//! readers with a colour-vision deficiency when the lines also differ in place.

use plotters::style::RGBColor;

/// The colours as `#rrggbb`.
pub const VEHICLE_COLORS: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Vehicle k's colour for plotters.
#[expect(
    clippy::expect_used,
    reason = "the palette is a constant table of hex colours"
)]
pub fn vehicle_color(k: usize) -> RGBColor {
    let hex = VEHICLE_COLORS[k % VEHICLE_COLORS.len()];
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).expect("the palette is hex");
    RGBColor(byte(1), byte(3), byte(5))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_parse_and_repeat_after_ten() {
        assert_eq!(vehicle_color(0), RGBColor(0x1f, 0x77, 0xb4));
        assert_eq!(vehicle_color(13), vehicle_color(3));
    }
}
