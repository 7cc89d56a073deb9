//! The recorder's MCAP writer: messages are framed into an in-memory chunk, and a full or
//! flushed chunk is compressed with zstd in one call and written with its message indexes.
//!
//! Why not `mcap::Writer`: it streams every record field into zstd as a separate small write,
//! which measured about twice the cost of compressing the same bytes at once (the recorder's
//! main cost). This writer produces the same kind of file (MCAP v0, profile `touchline`,
//! schemas and channels at the start of the data section, zstd chunks each followed by its
//! message indexes, then a summary with schemas, channels, statistics and chunk indexes,
//! summary offsets and CRCs), read back by the `mcap` crate and the Python `mcap` package in
//! the tests. Repair writes through it too, so the store has one MCAP writer.

use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::io::{self, Write};

const MAGIC: &[u8] = &[0x89, b'M', b'C', b'A', b'P', 0x30, b'\r', b'\n'];

mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const STATISTICS: u8 = 0x0B;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// Little-endian MCAP field encoders over a byte buffer.
trait Fields {
    fn u8(&mut self, v: u8);
    fn u16(&mut self, v: u16);
    fn u32(&mut self, v: u32);
    fn u64(&mut self, v: u64);
    fn string(&mut self, v: &str);
    fn len32_bytes(&mut self, v: &[u8]);
    /// Starts a record; returns where its length goes, for [`Fields::end_record`].
    fn begin_record(&mut self, opcode: u8) -> usize;
    fn end_record(&mut self, at: usize);
}

impl Fields for Vec<u8> {
    fn u8(&mut self, v: u8) {
        self.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn string(&mut self, v: &str) {
        self.len32_bytes(v.as_bytes());
    }
    fn len32_bytes(&mut self, v: &[u8]) {
        self.u32(len32(v.len()));
        self.extend_from_slice(v);
    }
    fn begin_record(&mut self, opcode: u8) -> usize {
        self.push(opcode);
        let at = self.len();
        self.u64(0);
        at
    }
    fn end_record(&mut self, at: usize) {
        let len = (self.len() - at - 8) as u64;
        if let Some(slot) = self.get_mut(at..at + 8) {
            slot.copy_from_slice(&len.to_le_bytes());
        }
    }
}

/// Lengths inside one recorder batch or chunk are far below 4 GiB; saturate rather than wrap.
fn len32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

struct ChunkIndex {
    start_ns: u64,
    end_ns: u64,
    offset: u64,
    length: u64,
    /// Channel id → offset of its message index record.
    index_offsets: Vec<(u16, u64)>,
    index_length: u64,
    compressed_size: u64,
    uncompressed_size: u64,
}

/// Writes one MCAP file through `out` (which should buffer; it is written in whole records).
pub(crate) struct ChunkedWriter<W: Write> {
    /// The file; taken by [`ChunkedWriter::finish`].
    out: Option<W>,
    /// Bytes written to `out` so far: the file offset of the next byte.
    pos: u64,
    /// CRC of everything written before the data end record.
    data_crc: crc32fast::Hasher,
    /// Schema and channel records as written, repeated in the summary.
    schemas: Vec<u8>,
    channels: Vec<u8>,
    schema_count: u16,
    channel_count: u16,
    /// The open chunk's records, uncompressed.
    chunk: Vec<u8>,
    chunk_bounds: Option<(u64, u64)>,
    /// Per channel of the open chunk: (log time, offset in the chunk) of each message.
    message_index: BTreeMap<u16, Vec<(u64, u64)>>,
    chunk_size_bytes: usize,
    compressor: zstd::bulk::Compressor<'static>,
    compressed: Vec<u8>,
    scratch: Vec<u8>,
    chunk_indexes: Vec<ChunkIndex>,
    message_count: u64,
    message_bounds: Option<(u64, u64)>,
    channel_message_counts: BTreeMap<u16, u64>,
}

impl<W: Write> ChunkedWriter<W> {
    /// Writes the magic and the header; chunks are compressed at zstd `level`.
    pub(crate) fn new(
        out: W,
        profile: &str,
        library: &str,
        level: i32,
        chunk_size_bytes: usize,
    ) -> io::Result<Self> {
        let mut writer = ChunkedWriter {
            out: Some(out),
            pos: 0,
            data_crc: crc32fast::Hasher::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            schema_count: 0,
            channel_count: 0,
            chunk: Vec::with_capacity(chunk_size_bytes + 64 * 1024),
            chunk_bounds: None,
            message_index: BTreeMap::new(),
            chunk_size_bytes,
            compressor: zstd::bulk::Compressor::new(level)?,
            compressed: Vec::new(),
            scratch: Vec::new(),
            chunk_indexes: Vec::new(),
            message_count: 0,
            message_bounds: None,
            channel_message_counts: BTreeMap::new(),
        };
        let mut head = MAGIC.to_vec();
        let at = head.begin_record(op::HEADER);
        head.string(profile);
        head.string(library);
        head.end_record(at);
        writer.emit(&head)?;
        Ok(writer)
    }

    fn out(&mut self) -> io::Result<&mut W> {
        self.out
            .as_mut()
            .ok_or_else(|| io::Error::other("the MCAP file is already finished"))
    }

    fn emit(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.out()?.write_all(bytes)?;
        self.data_crc.update(bytes);
        self.pos += bytes.len() as u64;
        Ok(())
    }

    /// Adds a schema (ids from 1) and writes its record.
    pub(crate) fn add_schema(
        &mut self,
        name: &str,
        encoding: &str,
        data: &[u8],
    ) -> io::Result<u16> {
        self.schema_count += 1;
        let id = self.schema_count;
        let mut rec = Vec::new();
        let at = rec.begin_record(op::SCHEMA);
        rec.u16(id);
        rec.string(name);
        rec.string(encoding);
        rec.len32_bytes(data);
        rec.end_record(at);
        self.emit(&rec)?;
        self.schemas.extend_from_slice(&rec);
        Ok(id)
    }

    /// Adds a channel without metadata (ids from 0) and writes its record.
    pub(crate) fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
    ) -> io::Result<u16> {
        let id = self.channel_count;
        self.channel_count += 1;
        let mut rec = Vec::new();
        let at = rec.begin_record(op::CHANNEL);
        rec.u16(id);
        rec.u16(schema_id);
        rec.string(topic);
        rec.string(message_encoding);
        rec.u32(0);
        rec.end_record(at);
        self.emit(&rec)?;
        self.channels.extend_from_slice(&rec);
        Ok(id)
    }

    /// Appends a message to the open chunk, ending the chunk once it is full.
    pub(crate) fn write_message(&mut self, header: &MessageHeader, data: &[u8]) -> io::Result<()> {
        let (channel_id, log_time_ns) = (header.channel_id, header.log_time);
        let offset = self.chunk.len() as u64;
        self.chunk.push(op::MESSAGE);
        self.chunk.u64(22 + data.len() as u64);
        self.chunk.u16(channel_id);
        self.chunk.u32(header.sequence);
        self.chunk.u64(log_time_ns);
        self.chunk.u64(header.publish_time);
        self.chunk.extend_from_slice(data);
        self.message_index
            .entry(channel_id)
            .or_default()
            .push((log_time_ns, offset));
        let widen = |b: Option<(u64, u64)>| match b {
            None => Some((log_time_ns, log_time_ns)),
            Some((lo, hi)) => Some((lo.min(log_time_ns), hi.max(log_time_ns))),
        };
        self.chunk_bounds = widen(self.chunk_bounds);
        self.message_bounds = widen(self.message_bounds);
        self.message_count += 1;
        *self.channel_message_counts.entry(channel_id).or_default() += 1;
        if self.chunk.len() >= self.chunk_size_bytes {
            self.end_chunk()?;
        }
        Ok(())
    }

    /// Compresses and writes the open chunk and its message indexes (nothing when empty).
    fn end_chunk(&mut self) -> io::Result<()> {
        let Some((start_ns, end_ns)) = self.chunk_bounds.take() else {
            return Ok(());
        };
        self.compressed.clear();
        let bound = zstd::zstd_safe::compress_bound(self.chunk.len());
        self.compressed.reserve(bound);
        self.compressor
            .compress_to_buffer(&self.chunk, &mut self.compressed)?;
        let mut rec = std::mem::take(&mut self.scratch);
        rec.clear();
        let at = rec.begin_record(op::CHUNK);
        rec.u64(start_ns);
        rec.u64(end_ns);
        rec.u64(self.chunk.len() as u64);
        rec.u32(crc32fast::hash(&self.chunk));
        rec.string("zstd");
        rec.u64(self.compressed.len() as u64);
        let content = rec.len() - at - 8 + self.compressed.len();
        if let Some(slot) = rec.get_mut(at..at + 8) {
            slot.copy_from_slice(&(content as u64).to_le_bytes());
        }
        let offset = self.pos;
        self.emit(&rec)?;
        let compressed = std::mem::take(&mut self.compressed);
        let written = self.emit(&compressed);
        self.compressed = compressed;
        written?;
        let length = self.pos - offset;
        rec.clear();
        let index_start = self.pos;
        let mut index_offsets = Vec::with_capacity(self.message_index.len());
        for (&channel_id, entries) in &self.message_index {
            index_offsets.push((channel_id, index_start + rec.len() as u64));
            let at = rec.begin_record(op::MESSAGE_INDEX);
            rec.u16(channel_id);
            rec.u32(len32(entries.len() * 16));
            for &(log_time, off) in entries {
                rec.u64(log_time);
                rec.u64(off);
            }
            rec.end_record(at);
        }
        self.emit(&rec)?;
        self.chunk_indexes.push(ChunkIndex {
            start_ns,
            end_ns,
            offset,
            length,
            index_offsets,
            index_length: rec.len() as u64,
            compressed_size: self.compressed.len() as u64,
            uncompressed_size: self.chunk.len() as u64,
        });
        self.scratch = rec;
        self.chunk.clear();
        self.message_index.clear();
        Ok(())
    }

    /// Ends the open chunk and hands everything written so far to `out` (and flushes it).
    pub(crate) fn flush(&mut self) -> io::Result<()> {
        self.end_chunk()?;
        self.out()?.flush()
    }

    /// Writes the data end record, the summary (schemas, channels, statistics, chunk
    /// indexes), the summary offsets, the footer and the closing magic; returns `out`.
    pub(crate) fn finish(mut self) -> io::Result<W> {
        self.end_chunk()?;
        let mut end = Vec::new();
        let at = end.begin_record(op::DATA_END);
        end.u32(self.data_crc.clone().finalize());
        end.end_record(at);
        self.emit(&end)?;

        let summary_start = self.pos;
        let mut summary = Vec::new();
        let mut groups = Vec::new();
        let schemas_start = summary.len();
        summary.extend_from_slice(&self.schemas);
        groups.push((op::SCHEMA, schemas_start, summary.len()));
        let channels_start = summary.len();
        summary.extend_from_slice(&self.channels);
        groups.push((op::CHANNEL, channels_start, summary.len()));
        let stats_start = summary.len();
        let at = summary.begin_record(op::STATISTICS);
        let (first_ns, last_ns) = self.message_bounds.unwrap_or((0, 0));
        summary.u64(self.message_count);
        summary.u16(self.schema_count);
        summary.u32(u32::from(self.channel_count));
        summary.u32(0);
        summary.u32(0);
        summary.u32(len32(self.chunk_indexes.len()));
        summary.u64(first_ns);
        summary.u64(last_ns);
        summary.u32(len32(self.channel_message_counts.len() * 10));
        for (&channel_id, &count) in &self.channel_message_counts {
            summary.u16(channel_id);
            summary.u64(count);
        }
        summary.end_record(at);
        groups.push((op::STATISTICS, stats_start, summary.len()));
        let chunks_start = summary.len();
        for c in &self.chunk_indexes {
            let at = summary.begin_record(op::CHUNK_INDEX);
            summary.u64(c.start_ns);
            summary.u64(c.end_ns);
            summary.u64(c.offset);
            summary.u64(c.length);
            summary.u32(len32(c.index_offsets.len() * 10));
            for &(channel_id, offset) in &c.index_offsets {
                summary.u16(channel_id);
                summary.u64(offset);
            }
            summary.u64(c.index_length);
            summary.string("zstd");
            summary.u64(c.compressed_size);
            summary.u64(c.uncompressed_size);
            summary.end_record(at);
        }
        if !self.chunk_indexes.is_empty() {
            groups.push((op::CHUNK_INDEX, chunks_start, summary.len()));
        }
        let offsets_start = summary.len();
        for (opcode, from, to) in groups {
            let at = summary.begin_record(op::SUMMARY_OFFSET);
            summary.u8(opcode);
            summary.u64(summary_start + from as u64);
            summary.u64((to - from) as u64);
            summary.end_record(at);
        }
        // The footer's CRC covers the summary and the footer up to the CRC field itself.
        summary.u8(op::FOOTER);
        summary.u64(20);
        summary.u64(summary_start);
        summary.u64(summary_start + offsets_start as u64);
        summary.u32(crc32fast::hash(&summary));
        summary.extend_from_slice(MAGIC);
        let mut out = self
            .out
            .take()
            .ok_or_else(|| io::Error::other("already finished"))?;
        out.write_all(&summary)?;
        self.pos += summary.len() as u64;
        out.flush()?;
        Ok(out)
    }
}

impl<W: Write> Drop for ChunkedWriter<W> {
    /// Unfinished (the recorder was dropped, or its writer thread ended): the open chunk is
    /// still written out, so that nothing handed over is lost; the file then reads like one
    /// whose writer died after a flush (no summary; `repair` indexes it).
    fn drop(&mut self) {
        if self.out.is_some() {
            if let Err(e) = self.flush() {
                tracing::warn!(error = %e, "writing out the open chunk of an unfinished MCAP file");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

    fn header(channel_id: u16, sequence: u32, log_time: u64) -> MessageHeader {
        MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        }
    }

    /// Reads `bytes` with every CRC checked (chunks, data section, summary); the opcodes of the
    /// records read, or the first error.
    fn validated_opcodes(bytes: &[u8]) -> Result<Vec<u8>, String> {
        let options = LinearReaderOptions::default()
            .with_validate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true);
        let mut reader = LinearReader::new_with_options(options);
        let mut rest = bytes;
        let mut opcodes = Vec::new();
        while let Some(event) = reader.next_event() {
            match event.map_err(|e| e.to_string())? {
                LinearReadEvent::ReadRequest(n) => {
                    let n = n.min(rest.len());
                    reader.insert(n).copy_from_slice(&rest[..n]);
                    reader.notify_read(n);
                    rest = &rest[n..];
                }
                LinearReadEvent::Record { opcode, .. } => opcodes.push(opcode),
            }
        }
        Ok(opcodes)
    }

    fn check_reads_back(chunk_size: usize, messages: u32) {
        let mut w = ChunkedWriter::new(Vec::new(), "touchline", "test", 1, chunk_size)
            .unwrap_or_else(|e| panic!("{e}"));
        let s = w.add_schema("a.S", "jsonschema", b"{}").unwrap_or_default();
        let c0 = w.add_channel(s, "/a", "json").unwrap_or_default();
        let c1 = w.add_channel(s, "/b", "json").unwrap_or_default();
        for i in 0..messages {
            let ch = if i.is_multiple_of(3) { c1 } else { c0 };
            let data = format!("{{\"i\":{i}}}");
            w.write_message(&header(ch, i, u64::from(i) * 10), data.as_bytes())
                .unwrap_or_else(|e| panic!("{e}"));
            if i == 7 {
                w.flush().unwrap_or_else(|e| panic!("{e}"));
            }
        }
        let bytes = w.finish().unwrap_or_else(|e| panic!("{e}"));
        let opcodes = validated_opcodes(&bytes).unwrap_or_else(|e| panic!("{e}"));
        let count = |o: u8| opcodes.iter().filter(|&&x| x == o).count();
        assert_eq!(count(op::MESSAGE), messages as usize);
        assert_eq!(
            (count(op::SCHEMA), count(op::CHANNEL)),
            (2, 4),
            "data and summary"
        );
        assert_eq!(count(op::FOOTER), 1);
        let read: Vec<(String, u32, u64, Vec<u8>)> = mcap::MessageStream::new(&bytes)
            .unwrap_or_else(|e| panic!("{e}"))
            .map(|m| {
                let m = m.unwrap_or_else(|e| panic!("{e}"));
                (
                    m.channel.topic.clone(),
                    m.sequence,
                    m.log_time,
                    m.data.to_vec(),
                )
            })
            .collect();
        assert_eq!(read.len(), messages as usize);
        for (i, (topic, seq, t, data)) in read.iter().enumerate() {
            let i = i as u32;
            assert_eq!(topic, if i.is_multiple_of(3) { "/b" } else { "/a" });
            assert_eq!((*seq, *t), (i, u64::from(i) * 10));
            assert_eq!(data, format!("{{\"i\":{i}}}").as_bytes());
        }
        let summary = mcap::Summary::read(&bytes)
            .unwrap_or_else(|e| panic!("{e}"))
            .unwrap_or_else(|| panic!("no summary"));
        let stats = summary
            .stats
            .clone()
            .unwrap_or_else(|| panic!("no statistics"));
        assert_eq!(stats.message_count, u64::from(messages));
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() >= 2, "the flush ends a chunk");
        // Indexed reading goes through the chunk indexes and the message indexes.
        let mut indexed = 0;
        for chunk in &summary.chunk_indexes {
            let index = summary
                .read_message_indexes(&bytes, chunk)
                .unwrap_or_else(|e| panic!("{e}"));
            for (channel, entries) in index {
                for entry in entries {
                    let m = summary
                        .seek_message(&bytes, chunk, &entry)
                        .unwrap_or_else(|e| panic!("{e}"));
                    assert_eq!(m.channel.id, channel.id);
                    assert_eq!(m.log_time, entry.log_time);
                    indexed += 1;
                }
            }
        }
        assert_eq!(indexed, messages);
    }

    #[test]
    fn chunked_files_read_back_with_the_mcap_crate() {
        check_reads_back(1 << 20, 40);
        check_reads_back(64, 300);
    }

    #[test]
    fn dropped_unfinished_the_open_chunk_is_still_written() {
        let mut bytes = Vec::new();
        {
            let mut w = ChunkedWriter::new(&mut bytes, "touchline", "test", 1, 1 << 20)
                .unwrap_or_else(|e| panic!("{e}"));
            let s = w.add_schema("a.S", "jsonschema", b"{}").unwrap_or_default();
            let c = w.add_channel(s, "/a", "json").unwrap_or_default();
            for i in 0..30u32 {
                w.write_message(&header(c, i, u64::from(i)), b"{}")
                    .unwrap_or_else(|e| panic!("{e}"));
            }
        }
        let options = mcap::read::Options::IgnoreEndMagic.into();
        let read = mcap::MessageStream::new_with_options(&bytes, options)
            .unwrap_or_else(|e| panic!("{e}"))
            .map(|m| m.map(|m| m.sequence).unwrap_or_else(|e| panic!("{e}")))
            .collect::<Vec<_>>();
        assert_eq!(read, (0..30).collect::<Vec<_>>());
        assert!(
            mcap::Summary::read(&bytes).is_err() || matches!(mcap::Summary::read(&bytes), Ok(None))
        );
    }

    #[test]
    fn a_corrupted_chunk_fails_its_crc() {
        let mut w = ChunkedWriter::new(Vec::new(), "touchline", "test", 1, 1 << 20)
            .unwrap_or_else(|e| panic!("{e}"));
        let s = w.add_schema("a.S", "jsonschema", b"{}").unwrap_or_default();
        let c = w.add_channel(s, "/a", "json").unwrap_or_default();
        for i in 0..50u32 {
            w.write_message(&header(c, i, 0), b"0123456789abcdef0123456789abcdef")
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let mut bytes = w.finish().unwrap_or_else(|e| panic!("{e}"));
        // Flip one byte of the chunk's uncompressed CRC: the chunk no longer checks.
        let summary = mcap::Summary::read(&bytes)
            .unwrap_or_else(|e| panic!("{e}"))
            .unwrap_or_else(|| panic!("no summary"));
        let chunk = &summary.chunk_indexes[0];
        let crc_at = chunk.chunk_start_offset as usize + 1 + 8 + 24;
        assert!(validated_opcodes(&bytes).is_ok());
        bytes[crc_at] ^= 0xff;
        let err = validated_opcodes(&bytes).err().unwrap_or_default();
        assert!(err.contains("crc") || err.contains("CRC"), "{err}");
    }
}
