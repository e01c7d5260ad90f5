//! XTF (eXtended Triton Format, Rev. 41): the de-facto side-scan survey format.
//!
//! - [`XtfReader`] streams packets with one reusable buffer: every packet is framed by its
//!   magic number `0xFACE` and `NumBytesThisRecord`; types other than side-scan pings (0),
//!   attitude (3) and raw navigation (107) are skipped by length and counted, never fatal; a truncated final packet is
//!   [`crate::Error::Truncated`], never read past.
//! - [`read_waterfalls`] builds one `u16` waterfall per sonar channel (rows = pings, columns =
//!   samples), in stored or nadir-outward order, ready for [`crate::WideImage::to_gray8`] and so
//!   for every segmenter of the workspace.
//! - [`PingWindows`] streams a line of any length as along-track windows of a fixed number of
//!   pings with an overlap, so memory holds one window.
//! - [`ChannelWaterfall::to_ground_range`] is the flat-seafloor slant-range correction.
//!
//! Written from the format's public specification (Triton Imaging, Rev. 41); no Rust crate
//! reads XTF. All multi-byte fields are little-endian.

mod header;
mod packet;
mod reader;
mod waterfall;

pub use header::{ChannelInfo, ChannelKind, FileHeader};
pub use packet::{
    Attitude, Packet, PingChannel, PingHeader, Samples, SonarPing, XtfTime, header_type,
};
pub use reader::{PacketCounts, XtfReader};
pub use waterfall::{
    ChannelWaterfall, GroundRangeWaterfall, PingWindow, PingWindows, SampleOrder, Waterfalls,
    WindowSpec, read_waterfalls,
};
