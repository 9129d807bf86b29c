// armlog mcap: the log as an MCAP file (the container Foxglove and PlotJuggler open): every
// message of every known type as JSON ("json" message encoding) with a JSON Schema per type
// ("jsonschema", from the messages/*.lcm definitions: lcm_schema.hpp), one MCAP channel per LCM
// channel, log time = the logger's timestamp, publish time = the message's utime. Written
// uncompressed in chunks, each followed by its message indexes, then a summary (schemas,
// channels, statistics, chunk indexes) and summary offsets, so that a reader can seek. All
// integers of the container are little-endian; times are nanoseconds.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <array>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"

namespace arm::armlog {

namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32), which MCAP uses.
class Crc32 {
 public:
  void add(const std::uint8_t* p, std::size_t n) {
    static const std::array<std::uint32_t, 256> table = [] {
      std::array<std::uint32_t, 256> t{};
      for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[i] = c;
      }
      return t;
    }();
    for (std::size_t i = 0; i < n; ++i) crc_ = table[(crc_ ^ p[i]) & 0xFFu] ^ (crc_ >> 8);
  }
  [[nodiscard]] std::uint32_t value() const { return crc_ ^ 0xFFFFFFFFu; }

 private:
  std::uint32_t crc_ = 0xFFFFFFFFu;
};

using Bytes = std::vector<std::uint8_t>;

void put(Bytes& b, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void u16(Bytes& b, std::uint64_t v) { put(b, v, 2); }
void u32(Bytes& b, std::uint64_t v) { put(b, v, 4); }
void u64(Bytes& b, std::uint64_t v) { put(b, v, 8); }
void str(Bytes& b, const std::string& s) {
  u32(b, s.size());
  b.insert(b.end(), s.begin(), s.end());
}
void raw(Bytes& b, const Bytes& s) { b.insert(b.end(), s.begin(), s.end()); }
/// <op><uint64 length><content>
void record(Bytes& b, Op op, const Bytes& content) {
  b.push_back(op);
  u64(b, content.size());
  raw(b, content);
}

struct SchemaRec {
  std::uint16_t id = 0;
  std::string name, data;
};
struct ChannelRec {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic;
  std::map<std::string, std::string> metadata;
};

Bytes schema_content(const SchemaRec& s) {
  Bytes b;
  u16(b, s.id);
  str(b, s.name);
  str(b, "jsonschema");
  str(b, s.data);
  return b;
}
Bytes channel_content(const ChannelRec& c) {
  Bytes b;
  u16(b, c.id);
  u16(b, c.schema_id);
  str(b, c.topic);
  str(b, "json");
  Bytes m;
  for (const auto& [k, v] : c.metadata) {
    str(m, k);
    str(m, v);
  }
  u32(b, m.size());
  raw(b, m);
  return b;
}

std::uint64_t ns(std::int64_t us) {
  // MCAP times are unsigned: a negative utime (not sent by the nodes) is written as 0.
  return us <= 0 ? 0 : static_cast<std::uint64_t>(us) * 1000u;
}

/// The file: everything written goes through here, so the data section CRC covers it all.
class Out {
 public:
  explicit Out(const std::string& path) : f_(path, std::ios::binary | std::ios::trunc) {
    if (!f_) throw InputError(fmt::format("cannot write -o '{}'", path));
  }
  void write(const Bytes& b) {
    f_.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    crc_.add(b.data(), b.size());
    pos_ += b.size();
  }
  [[nodiscard]] std::uint64_t pos() const { return pos_; }
  [[nodiscard]] std::uint32_t crc() const { return crc_.value(); }
  void restart_crc() { crc_ = Crc32{}; }
  bool close() {
    f_.close();
    return !f_.fail();
  }

 private:
  std::ofstream f_;
  Crc32 crc_;
  std::uint64_t pos_ = 0;
};

}  // namespace

int run_mcap(const McapOptions& o, std::ostream& out, std::ostream& err) {
  if (o.output.empty()) throw InputError("mcap needs -o RUN.mcap");
  if (o.chunk_size < 1024) throw InputError("--chunk-size is below 1024 bytes");
  Out file(o.output);
  {
    Bytes b(kMagic.begin(), kMagic.end());
    Bytes h;
    str(h, "");  // profile: none of the well-known ones (they are for ROS)
    str(h, "armlog mcap (lyapunov_arm)");
    record(b, kHeader, h);
    file.write(b);
  }

  std::map<std::string, SchemaRec> schemas;    // by type name
  std::map<std::string, ChannelRec> channels;  // by topic
  std::vector<const SchemaRec*> schema_order;
  std::vector<const ChannelRec*> channel_order;
  std::map<std::uint16_t, std::uint64_t> channel_counts;
  std::vector<Bytes> chunk_indexes;
  std::uint64_t messages = 0, first_time = 0, last_time = 0;
  std::uint32_t chunks = 0;
  std::int64_t malformed = 0;
  std::map<std::string, std::int64_t> unknown;

  // The chunk being filled.
  Bytes records;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
  std::uint64_t chunk_start = 0, chunk_end = 0;
  bool chunk_has_message = false;

  auto flush_chunk = [&] {
    if (records.empty()) return;
    Crc32 crc;
    crc.add(records.data(), records.size());
    Bytes c;
    u64(c, chunk_has_message ? chunk_start : 0);
    u64(c, chunk_has_message ? chunk_end : 0);
    u64(c, records.size());
    u32(c, crc.value());
    str(c, "");  // no compression
    u64(c, records.size());
    raw(c, records);
    Bytes chunk;
    record(chunk, kChunk, c);
    const std::uint64_t chunk_offset = file.pos();
    file.write(chunk);
    const std::uint64_t index_start = file.pos();
    Bytes offsets;  // Map<uint16, uint64>
    Bytes indexes;
    for (const auto& [id, entries] : index) {
      u16(offsets, id);
      u64(offsets, index_start + indexes.size());
      Bytes m;
      u16(m, id);
      u32(m, entries.size() * 16);
      for (const auto& [t, off] : entries) {
        u64(m, t);
        u64(m, off);
      }
      record(indexes, kMessageIndex, m);
    }
    file.write(indexes);
    Bytes ci;
    u64(ci, chunk_has_message ? chunk_start : 0);
    u64(ci, chunk_has_message ? chunk_end : 0);
    u64(ci, chunk_offset);
    u64(ci, chunk.size());
    u32(ci, offsets.size());
    raw(ci, offsets);
    u64(ci, indexes.size());
    str(ci, "");
    u64(ci, records.size());
    u64(ci, records.size());
    chunk_indexes.push_back(std::move(ci));
    ++chunks;
    records.clear();
    index.clear();
    chunk_has_message = false;
  };

  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "mcap", true},
      [&](const Event& e, const Classified& c) {
        if (!c.problem.empty()) {
          ++malformed;
          return true;
        }
        const LcmStruct* type = c.type != nullptr ? lcm_struct(c.type->name) : nullptr;
        if (type == nullptr) {
          ++unknown[e.channel];
          return true;
        }
        const Json msg = decode_classified(*type, e);
        auto s = schemas.find(type->name);
        if (s == schemas.end()) {
          SchemaRec rec;
          rec.id = static_cast<std::uint16_t>(schemas.size() + 1);
          rec.name = type->package.empty() ? type->name : type->package + "." + type->name;
          rec.data = json_schema(*type).dump(1);
          s = schemas.emplace(type->name, std::move(rec)).first;
          schema_order.push_back(&s->second);
          record(records, kSchema, schema_content(s->second));
        }
        auto ch = channels.find(e.channel);
        if (ch == channels.end()) {
          if (channels.size() >= 65535) {
            throw InputError(fmt::format("the log has more than 65535 channels, MCAP's limit"));
          }
          ChannelRec rec;
          rec.id = static_cast<std::uint16_t>(channels.size() + 1);
          rec.schema_id = s->second.id;
          rec.topic = e.channel;
          rec.metadata["lcm_type"] = type->name;
          rec.metadata["lcm_fingerprint"] =
              fmt::format("{:#018x}", static_cast<std::uint64_t>(c.type->fingerprint));
          ch = channels.emplace(e.channel, std::move(rec)).first;
          channel_order.push_back(&ch->second);
          record(records, kChannel, channel_content(ch->second));
        }
        const std::string text = msg.dump(-1, ' ', false, Json::error_handler_t::replace);
        const std::uint64_t log_time = ns(e.timestamp);
        const std::uint64_t publish_time = c.header ? ns(c.header->utime) : log_time;
        Bytes m;
        u16(m, ch->second.id);
        u32(m, c.header ? static_cast<std::uint32_t>(c.header->seq) : 0u);
        u64(m, log_time);
        u64(m, publish_time);
        m.insert(m.end(), text.begin(), text.end());
        index[ch->second.id].emplace_back(log_time, records.size());
        record(records, kMessage, m);
        if (!chunk_has_message) {
          chunk_start = chunk_end = log_time;
          chunk_has_message = true;
        }
        chunk_start = std::min(chunk_start, log_time);
        chunk_end = std::max(chunk_end, log_time);
        if (messages == 0) first_time = last_time = log_time;
        first_time = std::min(first_time, log_time);
        last_time = std::max(last_time, log_time);
        ++messages;
        ++channel_counts[ch->second.id];
        if (records.size() >= o.chunk_size) flush_chunk();
        return true;
      },
      err);
  flush_chunk();

  {
    Bytes d;
    u32(d, file.crc());  // every byte before the Data End record
    Bytes b;
    record(b, kDataEnd, d);
    file.write(b);
  }
  // Summary, grouped by opcode, each group located by a Summary Offset record.
  const std::uint64_t summary_start = file.pos();
  file.restart_crc();
  std::vector<std::tuple<Op, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](Op op, const std::vector<Bytes>& contents) {
    if (contents.empty()) return;
    Bytes b;
    for (const Bytes& c : contents) record(b, op, c);
    groups.emplace_back(op, file.pos(), b.size());
    file.write(b);
  };
  std::vector<Bytes> s_recs, c_recs;
  for (const SchemaRec* s : schema_order) s_recs.push_back(schema_content(*s));
  for (const ChannelRec* c : channel_order) c_recs.push_back(channel_content(*c));
  group(kSchema, s_recs);
  group(kChannel, c_recs);
  {
    Bytes st;
    u64(st, messages);
    u16(st, schemas.size());
    u32(st, channels.size());
    u32(st, 0);  // attachments
    u32(st, 0);  // metadata
    u32(st, chunks);
    u64(st, first_time);
    u64(st, last_time);
    Bytes counts;
    for (const auto& [id, n] : channel_counts) {
      u16(counts, id);
      u64(counts, n);
    }
    u32(st, counts.size());
    raw(st, counts);
    group(kStatistics, {st});
  }
  group(kChunkIndex, chunk_indexes);
  const std::uint64_t summary_offset_start = file.pos();
  {
    Bytes b;
    for (const auto& [op, start, length] : groups) {
      Bytes so;
      so.push_back(op);
      u64(so, start);
      u64(so, length);
      record(b, kSummaryOffset, so);
    }
    file.write(b);
  }
  {
    // The footer's CRC covers the summary through summary_offset_start.
    Bytes f;
    f.push_back(kFooter);
    u64(f, 8 + 8 + 4);
    u64(f, summary_start);
    u64(f, summary_offset_start);
    file.write(f);
    Bytes tail;
    u32(tail, file.crc());
    tail.insert(tail.end(), kMagic.begin(), kMagic.end());
    file.write(tail);
  }
  if (!file.close()) throw InputError(fmt::format("writing '{}' failed", o.output));

  fmt::print(out, "{}: {} messages on {} channels ({} types), {} chunks\n", o.output, messages,
             channels.size(), schemas.size(), chunks);
  for (const auto& [channel, n] : unknown) {
    fmt::print(err, "armlog mcap: {} messages on '{}' left out: a type armlog does not know\n", n,
               channel);
  }
  if (malformed > 0) {
    fmt::print(err, "armlog mcap: {} malformed messages left out (armlog info says where)\n",
               malformed);
  }
  return report_damage(r, o.skip_damaged, err);
}

}  // namespace arm::armlog
