//! The side panel's pixels kept in a texture on a software adapter, and
//! copied into the window while the panel looks the same.
//!
//! Why: egui repaints every widget every frame, and on a software rasteriser
//! (llvmpipe, lavapipe) its shader costs about as much per pixel as the 3D
//! scene does; the side panel's text and widgets were a third to a half of a
//! frame while an optimiser runs, though nothing in the panel changes then.
//!
//! How: after the frame's widgets are laid out, the shapes that egui painted
//! inside the panel (those whose clip rectangle lies within it, on the panel's
//! layer) are compared with last frame's. When they are equal two frames in a
//! row, they are tessellated and drawn once by egui's own renderer into a
//! texture of the target's format and the window's size (so that egui's
//! shader maps every vertex to the very same pixel position as in the
//! window's pass), and from then on replaced in the paint list by one paint
//! callback that copies the panel's pixels ([`super::compose`]).
//! Waiting for the second equal frame means the glyphs those shapes use are
//! in egui's font texture on the GPU (eframe uploads them after each frame).
//! Any change (hover, a click, a new value, scrolling, resizing) draws the
//! panel the usual way again. The copy takes each pixel from the same place,
//! so the window's pixels are the same as without the cache (a test checks).

use eframe::egui::{self, epaint::ClippedShape, layers::ShapeIdx};
use eframe::egui_wgpu::{RenderState, ScreenDescriptor, wgpu};

use crate::render::target::target_texture;

/// The cache: last frame's panel shapes and the texture drawn from them.
pub struct PanelCache {
    rs: RenderState,
    /// The panel shapes of the last frame, not yet drawn into the texture.
    previous: Option<Key>,
    /// What the texture holds.
    drawn: Option<Key>,
    texture: Option<([u32; 2], wgpu::TextureView)>,
    /// Frames shown from the texture, and frames drawn into it (for the frame benchmark).
    pub hits: usize,
    /// See [`Self::hits`].
    pub draws: usize,
    /// Off: the panel is drawn by egui every frame.
    pub enabled: bool,
}

/// What a panel looks like: the window's size in pixels, scale, fill and shapes.
#[derive(Clone, PartialEq)]
struct Key {
    screen_px: [u32; 2],
    pixels_per_point: f32,
    fill: egui::Color32,
    shapes: Vec<ClippedShape>,
}

impl PanelCache {
    /// A cache drawing with eframe's renderer.
    pub fn new(rs: &RenderState) -> Self {
        Self {
            rs: rs.clone(),
            previous: None,
            drawn: None,
            texture: None,
            hits: 0,
            draws: 0,
            enabled: true,
        }
    }

    /// Replaces the shapes that `panel` painted on `layer` this frame by a
    /// copy of their pixels when they are unchanged; the panel lies over a
    /// flat `fill`.
    pub fn apply(&mut self, ctx: &egui::Context, layer: egui::LayerId, panel: egui::Rect, fill: egui::Color32) {
        if !self.enabled {
            self.previous = None;
            return;
        }
        let ppp = ctx.pixels_per_point();
        let screen = (ctx.viewport_rect().size() * ppp).round();
        let max_px = self.rs.device.limits().max_texture_dimension_2d as f32;
        let (Some(rect), true) = (
            pixel_rect(panel, ppp),
            screen.min_elem() >= 1.0 && screen.max_elem() <= max_px,
        ) else {
            self.previous = None;
            return;
        };
        let Some((indices, shapes)) = ctx.graphics(|g| inside(g.get(layer)?.all_entries(), rect)) else {
            self.previous = None;
            return;
        };
        let key = Key {
            screen_px: [screen.x as u32, screen.y as u32],
            pixels_per_point: ppp,
            fill,
            shapes,
        };
        if self.drawn.as_ref() != Some(&key) {
            if self.previous.as_ref() != Some(&key) {
                self.previous = Some(key);
                return;
            }
            self.draw(ctx, key);
        }
        self.hits += 1;
        ctx.graphics_mut(|g| {
            let list = g.entry(layer);
            list.set(ShapeIdx(indices.start), rect, super::compose::panel_copy(rect));
            for i in indices.start + 1..indices.end {
                list.reset_shape(ShapeIdx(i));
            }
        });
    }

    /// Draws `key`'s shapes into the texture.
    fn draw(&mut self, ctx: &egui::Context, key: Key) {
        let [w, h] = key.screen_px;
        let rs = self.rs.clone();
        if self.texture.as_ref().is_none_or(|(size, _)| *size != [w, h]) {
            let extent = wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            };
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            let texture = target_texture(&rs.device, "side panel", extent, rs.target_format, 1, usage);
            let view = texture.create_view(&Default::default());
            super::compose::set_panel_texture(&rs, &view);
            self.texture = Some(([w, h], view));
        }
        let Some((_, view)) = &self.texture else {
            return;
        };
        let primitives = ctx.tessellate(key.shapes.clone(), key.pixels_per_point);
        let screen = ScreenDescriptor {
            size_in_pixels: [w, h],
            pixels_per_point: key.pixels_per_point,
        };
        let mut encoder = rs.device.create_command_encoder(&Default::default());
        let mut renderer = rs.renderer.write();
        let commands = renderer.update_buffers(&rs.device, &rs.queue, &mut encoder, &primitives, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("side panel"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(super::compose::target_color(&rs, key.fill)),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            renderer.render(&mut pass, &primitives, &screen);
        }
        rs.queue.submit(commands.into_iter().chain([encoder.finish()]));
        self.draws += 1;
        self.drawn = Some(key);
        self.previous = None;
    }
}

impl super::QuadplanApp {
    /// Frames whose side panel was copied from its cache, and draws into
    /// the cache; `None` without one (not a software adapter).
    pub fn panel_cache_counts(&self) -> Option<(usize, usize)> {
        self.panel_cache.as_ref().map(|c| (c.hits, c.draws))
    }

    /// Turns the side panel's cache on or off (where there is one).
    pub fn set_panel_cache(&mut self, on: bool) {
        if let Some(c) = &mut self.panel_cache {
            c.enabled = on;
        }
    }
}

/// `panel` grown to whole physical pixels (in points), or `None` when it is empty.
fn pixel_rect(panel: egui::Rect, ppp: f32) -> Option<egui::Rect> {
    let (min, max) = ((panel.min.to_vec2() * ppp).floor(), (panel.max.to_vec2() * ppp).ceil());
    (min.x >= 0.0 && min.y >= 0.0 && max.x > min.x && max.y > min.y)
        .then(|| egui::Rect::from_min_max((min / ppp).to_pos2(), (max / ppp).to_pos2()))
}

/// The run of shapes whose clip rectangle lies within `rect`, and their
/// indices; `None` when there is none, or when another shape lies between
/// them (it might be drawn over them, and the copy would then cover it).
fn inside<'a>(
    entries: impl Iterator<Item = &'a ClippedShape>,
    rect: egui::Rect,
) -> Option<(std::ops::Range<usize>, Vec<ClippedShape>)> {
    let mut run: Option<std::ops::Range<usize>> = None;
    let mut shapes = Vec::new();
    for (i, s) in entries.enumerate() {
        if !rect.contains_rect(s.clip_rect) {
            continue;
        }
        match &mut run {
            None => run = Some(i..i + 1),
            Some(r) if r.end == i => r.end += 1,
            Some(_) => return None,
        }
        shapes.push(s.clone());
    }
    run.map(|r| (r, shapes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(clip: egui::Rect) -> ClippedShape {
        ClippedShape {
            clip_rect: clip,
            shape: egui::Shape::Noop,
            transform_after_tessellation: egui::emath::TSTransform::IDENTITY,
        }
    }

    #[test]
    fn pixel_rect_snaps_outwards_and_refuses_empty() {
        let r = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(300.4, 720.0));
        let snapped = pixel_rect(r, 1.5).unwrap();
        assert!((snapped.max.x * 1.5 - 451.0).abs() < 1e-3 && (snapped.max.y * 1.5 - 1080.0).abs() < 1e-3);
        assert!(snapped.contains_rect(r));
        let empty = egui::Rect::from_min_max(egui::pos2(10.0, 10.0), egui::pos2(10.0, 50.0));
        assert!(pixel_rect(empty, 1.0).is_none());
        assert!(pixel_rect(egui::Rect::NOTHING, 1.0).is_none());
    }

    #[test]
    fn inside_takes_one_contiguous_run_only() {
        let panel = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(100.0, 100.0));
        let inner = egui::Rect::from_min_max(egui::pos2(5.0, 5.0), egui::pos2(50.0, 50.0));
        let outer = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(500.0, 500.0));
        let list = [shape(outer), shape(inner), shape(panel), shape(outer)];
        let (run, shapes) = inside(list.iter(), panel).unwrap();
        assert_eq!((run, shapes.len()), (1..3, 2));
        let split = [shape(inner), shape(outer), shape(inner)];
        assert!(inside(split.iter(), panel).is_none());
        assert!(inside([shape(outer)].iter(), panel).is_none());
    }
}
