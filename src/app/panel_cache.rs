//! A panel's pixels (the side panel's, the bottom panel's) kept in a texture
//! on a software adapter, and copied into the window while the panel looks
//! the same.
//!
//! Why: egui repaints every widget every frame, and on a software rasteriser
//! (llvmpipe, lavapipe) its shader costs about as much per pixel as the 3D
//! scene does; the side panel's text and widgets were a quarter to a half of a
//! frame while an optimiser runs, though nothing in the panel changes then,
//! and the convergence plot does not change while a flight plays.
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
//! Widgets the panel marks live (the playback time) are left out of the
//! cache and drawn by egui over the copy, every frame. Any other change
//! (hover, a click, a new value, scrolling, resizing) draws the
//! panel the usual way again. The copy takes each pixel from the same place,
//! so the window's pixels are the same as without the cache (a test checks).

use eframe::egui::{self, epaint::ClippedShape, layers::ShapeIdx};
use eframe::egui_wgpu::{RenderState, ScreenDescriptor, wgpu};

use crate::render::target::target_texture;

/// The cache: last frame's panel shapes and the texture drawn from them.
pub struct PanelCache {
    rs: RenderState,
    /// Which of the compositor's panel copies it uses.
    slot: usize,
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
    /// A cache drawing with eframe's renderer, copied through the
    /// compositor's panel `slot` (one per panel).
    pub fn new(rs: &RenderState, slot: usize) -> Self {
        Self {
            rs: rs.clone(),
            slot,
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
    pub fn apply(
        &mut self,
        ctx: &egui::Context,
        layer: egui::LayerId,
        panel: egui::Rect,
        live: &[egui::Rect],
        fill: egui::Color32,
    ) {
        if !self.enabled {
            self.previous = None;
            return;
        }
        let ppp = ctx.pixels_per_point();
        let screen = (ctx.viewport_rect().size() * ppp).round();
        let max_px = self.rs.device.limits().max_texture_dimension_2d as f32;
        if !(panel.is_positive() && screen.min_elem() >= 1.0 && screen.max_elem() <= max_px) {
            self.previous = None;
            return;
        }
        // egui rounds every clip rectangle and callback viewport to whole
        // pixels the same way; the copy gets the panel's rectangle for both,
        // so it writes the pixels the panel's shapes may touch and no others
        // (a neighbouring panel's are its own).
        let clip = panel.expand(0.01);
        let Some(PanelShapes { run, cached, live }) = ctx.graphics(|g| inside(g.get(layer)?.all_entries(), clip, live))
        else {
            self.previous = None;
            return;
        };
        let key = Key {
            screen_px: [screen.x as u32, screen.y as u32],
            pixels_per_point: ppp,
            fill,
            shapes: cached,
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
            list.set(ShapeIdx(run.start), panel, super::compose::panel_copy(panel, self.slot));
            for i in run.start + 1..run.end {
                list.reset_shape(ShapeIdx(i));
            }
            // The live widgets over the copy, in their order (nothing outside
            // the panel overlaps them: other panels clip to their own rectangles).
            for (_, shape) in live {
                let idx = list.add(shape.clip_rect, egui::Shape::Noop);
                list.mutate_shape(idx, |s| *s = shape);
            }
        });
    }

    /// Draws `key`'s shapes into the texture.
    fn draw(&mut self, ctx: &egui::Context, key: Key) {
        let [w, h] = key.screen_px;
        let rs = self.rs.clone();
        if self.texture.as_ref().is_some_and(|(size, _)| *size != [w, h]) {
            self.texture = None;
        }
        let slot = self.slot;
        let (_, view) = self.texture.get_or_insert_with(|| {
            let extent = wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            };
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            let texture = target_texture(&rs.device, "panel cache", extent, rs.target_format, 1, usage);
            let view = texture.create_view(&Default::default());
            super::compose::set_panel_texture(&rs, slot, &view);
            ([w, h], view)
        });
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
                    label: Some("panel cache"),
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

/// The side and the bottom panel's caches.
pub struct PanelCaches {
    /// The side panel's (slot 0).
    pub side: PanelCache,
    /// The bottom panel's (slot 1).
    pub bottom: PanelCache,
}

impl PanelCaches {
    /// Both caches on eframe's renderer.
    pub fn new(rs: &RenderState) -> Self {
        Self {
            side: PanelCache::new(rs, 0),
            bottom: PanelCache::new(rs, 1),
        }
    }
}

/// Frames copied from each panel's cache, and draws into it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PanelCacheCounts {
    /// The side panel's (copied, drawn).
    pub side: (usize, usize),
    /// The bottom panel's (copied, drawn).
    pub bottom: (usize, usize),
}

impl super::QuadplanApp {
    /// Frames whose panels were copied from their caches, and draws into
    /// them; `None` without caches (not a software adapter).
    pub fn panel_cache_counts(&self) -> Option<PanelCacheCounts> {
        self.panel_cache.as_ref().map(|c| PanelCacheCounts {
            side: (c.side.hits, c.side.draws),
            bottom: (c.bottom.hits, c.bottom.draws),
        })
    }

    /// Turns the panel caches on or off (where there are).
    pub fn set_panel_cache(&mut self, on: bool) {
        if let Some(c) = &mut self.panel_cache {
            c.side.enabled = on;
            c.bottom.enabled = on;
        }
    }
}

/// The panel's shapes on its layer.
#[derive(Debug)]
struct PanelShapes {
    /// Indices of the run of shapes whose clip rectangle lies within the panel.
    run: std::ops::Range<usize>,
    /// Those the cache may hold.
    cached: Vec<ClippedShape>,
    /// Those over a live rectangle, with their indices: egui draws them every
    /// frame, after the copy.
    live: Vec<(usize, ClippedShape)>,
}

/// The run of shapes whose clip rectangle lies within `rect`, split by
/// whether they cover one of the `live` rectangles (widgets that change every
/// frame); `None` when there is no such run, when another shape lies between
/// them (it might be drawn over them, and the copy would then cover it), or
/// when a live shape overlaps one the cache would hold (drawing it after the
/// copy could change which is on top).
fn inside<'a>(
    entries: impl Iterator<Item = &'a ClippedShape>,
    rect: egui::Rect,
    live: &[egui::Rect],
) -> Option<PanelShapes> {
    let mut run: Option<std::ops::Range<usize>> = None;
    let (mut cached, mut live_shapes) = (Vec::new(), Vec::new());
    for (i, s) in entries.enumerate() {
        if !rect.contains_rect(s.clip_rect) {
            continue;
        }
        match &mut run {
            None => run = Some(i..i + 1),
            Some(r) if r.end == i => r.end += 1,
            Some(_) => return None,
        }
        let bounds = s.shape.visual_bounding_rect();
        if live.iter().any(|l| l.intersects(bounds)) {
            live_shapes.push((i, s.clone()));
        } else {
            cached.push(s.clone());
        }
    }
    let overlap = live_shapes.iter().any(|(_, l)| {
        let b = l.shape.visual_bounding_rect().intersect(l.clip_rect);
        cached
            .iter()
            .any(|c| b.intersects(c.shape.visual_bounding_rect().intersect(c.clip_rect)))
    });
    match (run, overlap) {
        (Some(run), false) => Some(PanelShapes {
            run,
            cached,
            live: live_shapes,
        }),
        _ => None,
    }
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
    fn inside_takes_one_contiguous_run_only() {
        let panel = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(100.0, 100.0));
        let inner = egui::Rect::from_min_max(egui::pos2(5.0, 5.0), egui::pos2(50.0, 50.0));
        let outer = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(500.0, 500.0));
        let list = [shape(outer), shape(inner), shape(panel), shape(outer)];
        let found = inside(list.iter(), panel, &[]).unwrap();
        assert_eq!((found.run, found.cached.len(), found.live.len()), (1..3, 2, 0));
        let split = [shape(inner), shape(outer), shape(inner)];
        assert!(inside(split.iter(), panel, &[]).is_none());
        assert!(inside([shape(outer)].iter(), panel, &[]).is_none());
    }

    fn filled(clip: egui::Rect, r: egui::Rect) -> ClippedShape {
        ClippedShape {
            shape: egui::Shape::rect_filled(r, 0.0, egui::Color32::RED),
            ..shape(clip)
        }
    }

    #[test]
    fn shapes_over_a_live_rect_are_left_to_egui_unless_they_overlap_cached_ones() {
        let panel = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(100.0, 100.0));
        let row = |y: f32| egui::Rect::from_min_max(egui::pos2(5.0, y), egui::pos2(95.0, y + 10.0));
        let list = [
            filled(panel, row(10.0)),
            filled(panel, row(40.0)),
            filled(panel, row(70.0)),
        ];
        let found = inside(list.iter(), panel, &[row(40.0)]).unwrap();
        assert_eq!((found.run, found.cached.len()), (0..3, 2));
        assert_eq!(found.live.iter().map(|(i, _)| *i).collect::<Vec<_>>(), vec![1]);
        // A live shape reaching over a cached one: no cache this frame.
        let tall = egui::Rect::from_min_max(egui::pos2(5.0, 5.0), egui::pos2(95.0, 50.0));
        let list = [filled(panel, row(10.0)), filled(panel, tall)];
        assert!(inside(list.iter(), panel, &[row(40.0)]).is_none());
    }
}
