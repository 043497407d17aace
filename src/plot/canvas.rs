//! One drawing backend for both files of a figure: [`Canvas`] is the PNG's bitmap or the
//! SVG text, and forwards every call to the one it is. The figures are then compiled once,
//! not once per backend (plotters' chart code, monomorphized for each, was a seventh of the
//! library's optimization time); each file's bytes are those its own backend draws.

use plotters::backend::{BitMapBackend, SVGBackend};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// The backend a figure is drawn on.
pub enum Canvas<'a> {
    /// RGB pixels (the PNG).
    Bitmap(BitMapBackend<'a>),
    /// SVG text.
    Svg(SVGBackend<'a>),
}

/// What either backend reports (shown as the backend's own error).
pub struct CanvasError(Box<dyn std::error::Error + Send + Sync>);

impl std::fmt::Debug for CanvasError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(&self.0, f)
    }
}

impl std::fmt::Display for CanvasError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&self.0, f)
    }
}

impl std::error::Error for CanvasError {}

/// `r` with the backend's own error boxed.
fn boxed<T, E: std::error::Error + Send + Sync + 'static>(
    r: Result<T, DrawingErrorKind<E>>,
) -> Result<T, DrawingErrorKind<CanvasError>> {
    r.map_err(|e| match e {
        DrawingErrorKind::DrawingError(e) => {
            DrawingErrorKind::DrawingError(CanvasError(Box::new(e)))
        }
        DrawingErrorKind::FontError(e) => DrawingErrorKind::FontError(e),
    })
}

/// The same call on whichever backend `self` is.
macro_rules! forward {
    ($self:ident, $b:ident => $call:expr) => {
        match $self {
            Canvas::Bitmap($b) => boxed($call),
            Canvas::Svg($b) => boxed($call),
        }
    };
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = CanvasError;

    fn get_size(&self) -> (u32, u32) {
        match self {
            Canvas::Bitmap(b) => b.get_size(),
            Canvas::Svg(b) => b.get_size(),
        }
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.ensure_prepared())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.present())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_pixel(point, color))
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_line(from, to, style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_rect(upper_left, bottom_right, style, fill))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_path(path, style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_circle(center, radius, style, fill))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.fill_polygon(vert, style))
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_text(text, style, pos))
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.estimate_text_size(text, style))
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.blit_bitmap(pos, size, src))
    }
}

#[cfg(test)]
mod tests {
    use super::Canvas;
    use plotters::backend::{BitMapBackend, SVGBackend};
    use plotters::coord::Shift;
    use plotters::prelude::*;

    /// Text, a thick path, filled and open shapes: calls that each backend draws its own
    /// way (plotters' defaults rasterize them through `draw_pixel`).
    fn scene<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>) {
        super::super::register_font();
        root.fill(&WHITE).unwrap();
        let mut chart = ChartBuilder::on(root)
            .caption("Canvas", ("sans-serif", 14))
            .margin(6)
            .x_label_area_size(24)
            .y_label_area_size(30)
            .build_cartesian_2d(0.0..1.0, -1.0..1.0)
            .unwrap();
        chart.configure_mesh().draw().unwrap();
        let wave = (0..40).map(|i| (i as f64 / 40.0, (i as f64 / 4.0).sin()));
        chart
            .draw_series(LineSeries::new(wave, BLUE.stroke_width(3)))
            .unwrap();
        root.draw(&Circle::new((40, 40), 9, RED.filled())).unwrap();
        root.draw(&Rectangle::new([(60, 30), (90, 50)], GREEN))
            .unwrap();
        let triangle = vec![(100, 60), (130, 20), (150, 70)];
        root.draw(&Polygon::new(triangle, BLACK.mix(0.4))).unwrap();
        root.present().unwrap();
    }

    #[test]
    fn each_file_is_what_its_own_backend_draws() {
        let size = (160, 120);
        let (mut own, mut canvas) = (vec![0u8; 160 * 120 * 3], vec![0u8; 160 * 120 * 3]);
        scene(&BitMapBackend::with_buffer(&mut own, size).into_drawing_area());
        scene(&Canvas::Bitmap(BitMapBackend::with_buffer(&mut canvas, size)).into_drawing_area());
        assert!(own.iter().any(|&p| p != 255), "the scene draws something");
        assert!(own == canvas, "the PNG's pixels");
        let (mut own, mut canvas) = (String::new(), String::new());
        scene(&SVGBackend::with_string(&mut own, size).into_drawing_area());
        scene(&Canvas::Svg(SVGBackend::with_string(&mut canvas, size)).into_drawing_area());
        assert!(own.contains("<text") && own.contains("<polygon"));
        assert_eq!(own, canvas, "the SVG's text");
    }
}
