//! The TI IWR1843 + DCA1000 device model: `.cfg` → [`RadarConfig`], antenna geometry, the
//! [`AdcFrame`] I/Q cube, and the DCA1000 capture formats.
//!
//! API boundary: every other crate sees the device only through this crate, and a real capture
//! enters the pipeline here, indistinguishable from a simulated one.
#![warn(unreachable_pub, unnameable_types)]

mod bin_io;
mod cfg;
mod device;
pub mod exact_array;
mod frame;
mod geometry;
mod imu;
mod number;
mod offset_binary;
mod packet;
mod pcap;
mod reassembly;
mod source;

pub use bin_io::{
    BinError, BinLayout, BinReader, BinWriter, PartialFrame, WordGrouping, read_capture,
};
pub use cfg::{
    AdcBits, AdcCfg, AdcFormat, AdcbufCfg, CfgError, CfgErrorKind, CfgLine, ChannelCfg, ChirpCfg,
    ChirpParams, CommandLines, FrameCfg, IqOrder, MAX_LINE_BYTES, MAX_TOKENS, OtherCommand,
    ProfileCfg, RadarConfig, SPEED_OF_LIGHT_M_S, VelocityAxis, limits,
};
pub use device::{BOARDS, Board, DeviceEvidence, DeviceFamily, DeviceInfo};
pub use frame::{AdcFrame, FrameShape};
pub use geometry::{
    ANTENNA_DESIGN_FREQ_HZ, ArrayGeometry, VirtualArray, VirtualChannel, element_spacing_m,
};
pub use imu::{IMU_CSV_HEADER, ImuCsvError, ImuSample, read_imu_csv, write_imu_csv};
pub use num_complex::Complex32;
pub use number::compact_number;
pub use offset_binary::{OffsetBinaryCheck, offset_binary_to_twos_complement};
pub use packet::{
    DEFAULT_PAYLOAD_BYTES, MAX_PAYLOAD_BYTES, Packet, PacketError, RAW0_HEADER_BYTES, Raw0Reader,
    UDP_HEADER_BYTES, packetize,
};
pub use pcap::{DCA1000_DATA_PORT, PcapPackets, PcapStats};
pub use reassembly::{
    ByteRange, Conflict, FrameGap, FrameStats, RawFrame, Reassembler, ReassemblyOptions,
    ReassemblyReport, read_raw0,
};
pub use source::{PacketFrames, PacketInput, PacketSource, UdpDirPackets, UdpDirStats};
