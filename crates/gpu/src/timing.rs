//! Frame timing: GPU timestamps around each render pass where the adapter has
//! `Features::TIMESTAMP_QUERY`, and always the wall time of submit-and-wait.

use crate::GpuError;
use serde::Serialize;

/// Where the per-frame milliseconds come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TimingSource {
    /// GPU timestamps written at the beginning and end of the render pass.
    Timestamp,
    /// Wall time from submit to the queue being idle.
    Wall,
}

/// A query set with two timestamps per frame, and the buffers to read them back.
pub struct FrameTimer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    frames: u32,
}

/// Most frames one timer records (two queries each; a query set holds at most 4096).
pub const MAX_FRAMES: u32 = 2048;

impl FrameTimer {
    /// A timer for `frames` frames (1..=[`MAX_FRAMES`]).
    pub fn new(device: &wgpu::Device, frames: u32) -> FrameTimer {
        let frames = frames.clamp(1, MAX_FRAMES);
        let count = 2 * frames;
        let size = u64::from(count) * 8;
        let set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("frame timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count,
        });
        let resolve = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp resolve"),
            size,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp read"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        FrameTimer {
            set,
            resolve,
            read,
            frames,
        }
    }

    /// The timestamp writes of frame `f`'s render pass.
    pub fn writes(&self, f: u32) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * f),
            end_of_pass_write_index: Some(2 * f + 1),
        }
    }

    /// Resolves every frame's pair and returns the pass durations in milliseconds.
    pub fn read_ms(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<f64>, GpuError> {
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.resolve_query_set(&self.set, 0..2 * self.frames, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, self.read.size());
        queue.submit([encoder.finish()]);
        let bytes = map_read(device, &self.read)?;
        let ticks: &[u64] = bytemuck::cast_slice(&bytes);
        let period_ns = f64::from(queue.get_timestamp_period());
        Ok(ticks
            .chunks_exact(2)
            .map(|p| p[1].saturating_sub(p[0]) as f64 * period_ns * 1e-6)
            .collect())
    }
}

/// Waits for the queue to finish all submitted work.
pub fn wait(device: &wgpu::Device) -> Result<(), GpuError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Device(format!("poll: {e}")))
}

/// Maps `buffer` for reading, waits, copies its contents out and unmaps it.
pub fn map_read(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    wait(device)?;
    rx.recv()
        .map_err(|e| GpuError::Device(format!("map: {e}")))?
        .map_err(|e| GpuError::Device(format!("map: {e}")))?;
    let out = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Device(format!("mapped range: {e:?}")))?
        .to_vec();
    buffer.unmap();
    Ok(out)
}

/// Median of `v` (0 for an empty slice); NaNs are ignored.
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return 0.0;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(super::median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(super::median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(super::median(&[]), 0.0);
        assert_eq!(super::median(&[f64::NAN, 1.0]), 1.0);
    }
}
