"""The LCM event log format (lcm-logger's), read without trusting it.

A port of armlog's checked reader (tools/armlog/log_reader.cpp), with the same rules and the
same damage reports, word for word:

    event: int32 magic 0xEDA1DA01, int64 event number, int64 timestamp [us], int32 channel
           length, int32 data length, channel bytes (no terminator), data bytes; big-endian

Reading stops at the first event it cannot trust (a cut event, a bad magic, an event number that
is not the previous one + 1, a first event not numbered 0, a channel length outside 1..999, a
negative data length, a non-printable channel byte, lengths that do not end at an event
boundary); with skip_damaged it resynchronises at the next plausible event instead.
"""
import os
import struct

MAGIC = 0xEDA1DA01
MAGIC_BYTES = b"\xed\xa1\xda\x01"
HEADER_SIZE = 28
MAX_CHANNEL_LENGTH = 1000  # exclusive, as LCM's eventlog.c
SCAN_BLOCK = 1 << 16
_HEADER = struct.Struct(">Iqqii")
_INT64_MAX = (1 << 63) - 1


def _successor(n):
    # Wraps at INT64_MAX as the C++ reader does (then no event can follow).
    return -(1 << 63) if n == _INT64_MAX else n + 1


class InputError(Exception):
    """The file cannot be opened or is not a regular file (armlog's exit status 2)."""


class Event:
    __slots__ = ("number", "index", "timestamp", "offset", "channel", "data")

    def __init__(self, number, index, timestamp, offset, channel, data):
        self.number = number        # the log's event number
        self.index = index          # 0-based position among the complete events delivered
        self.timestamp = timestamp  # [us] log time (when the logger received it)
        self.offset = offset        # byte offset of its magic in the file
        self.channel = channel
        self.data = data

    def __repr__(self):
        return f"Event(#{self.number} {self.channel!r} {len(self.data)} bytes @ {self.offset})"


class Damage:
    __slots__ = ("offset", "event_index", "reason", "resume_offset")

    def __init__(self, offset, event_index, reason, resume_offset=0):
        self.offset = offset            # byte offset where the damage starts
        self.event_index = event_index  # complete events delivered before it
        self.reason = reason
        self.resume_offset = resume_offset  # skip_damaged: where reading resumed; else 0

    def describe(self, path):
        return describe(path, self)

    def __repr__(self):
        return f"Damage(offset={self.offset}, event_index={self.event_index}, {self.reason!r})"


def describe(path, d):
    """The one-line report armlog prints after 'armlog: '."""
    rest = "; reading stopped there (--skip-damaged reads on)"
    if d.resume_offset > d.offset:
        rest = f"; skipped to byte offset {d.resume_offset}"
    return (f"damaged log '{path}': at byte offset {d.offset} (event #{d.event_index}, counting "
            f"complete events from 0): {d.reason}; {d.event_index} complete events before it{rest}")


class LogReader:
    """Iterates over the complete events of a log; .damage lists what could not be read."""

    def __init__(self, path, skip_damaged=False):
        self.path = path
        self.skip = skip_damaged
        try:
            fd = os.open(path, os.O_RDONLY)
        except OSError as e:
            raise InputError(f"cannot open log file '{path}': {e.strerror}") from None
        try:
            st = os.fstat(fd)
            import stat
            if not stat.S_ISREG(st.st_mode):
                raise InputError(f"cannot read log file '{path}': not a regular file")
            with os.fdopen(os.dup(fd), "rb") as f:
                self.buf = f.read()
        finally:
            os.close(fd)
        self.size = len(self.buf)
        self.pos = 0
        self.delivered = 0
        self.last_number = 0
        self.have_number = False
        self.resynced = False
        self.stopped = False
        self.damage = []

    def __iter__(self):
        while True:
            e = self.next()
            if e is None:
                return
            yield e

    # ---- the checks, as log_reader.cpp ----

    def _header_at(self, at):
        if at > self.size or HEADER_SIZE > self.size - at:
            return None
        return _HEADER.unpack_from(self.buf, at)

    def _magic_at(self, at):
        return self.buf[at:at + 4] == MAGIC_BYTES

    def _check_event(self, at, h, check_magic, exact_number, expected, want_channel):
        magic, number, _ts, clen, dlen = h
        if check_magic and magic != MAGIC:
            return f"bad magic 0x{magic:08X} (an event starts with 0x{MAGIC:08X})", None
        if exact_number and number != expected:
            return (f"event number {number}, expected {expected} (one more than the previous "
                    "event's)"), None
        if not exact_number and number < expected:
            return f"event number {number} is below {expected}", None
        if clen <= 0 or clen >= MAX_CHANNEL_LENGTH:
            return f"channel length {clen} is outside 1..{MAX_CHANNEL_LENGTH - 1}", None
        if dlen < 0:
            return f"negative data length {dlen}", None
        need = HEADER_SIZE + clen + dlen
        if at + need > self.size:
            return (f"truncated: the event needs {need} bytes (channel {clen}, data {dlen}) but the "
                    f"file has {self.size - at} left (cut short, or a corrupted length)"), None
        name = self.buf[at + HEADER_SIZE:at + HEADER_SIZE + clen]
        for i, c in enumerate(name):
            if c < 0x20 or c > 0x7E:
                return (f"channel name has the non-printable byte 0x{c:02X} at position {i}",
                        None)
        if want_channel:
            bad = self._check_boundary(at, h, need)
            if bad:
                return bad, None
            return "", name.decode("ascii")
        return "", None

    def _check_boundary(self, at, h, need):
        _m, number, _ts, clen, dlen = h
        end = at + need
        left = self.size - end

        def bad_length():
            return (f"the event's lengths (channel {clen}, data {dlen}) do not end at an event "
                    f"boundary (byte offset {end}): a corrupted length")

        if left == 0:
            return ""
        if left < 4:
            return "" if self.buf[end:end + left] == MAGIC_BYTES[:left] else bad_length()
        magic = self._magic_at(end)
        if left < HEADER_SIZE:
            return "" if magic else bad_length()
        nxt = self._header_at(end)
        if nxt is None:
            return bad_length()
        if magic and nxt[1] == _successor(number):
            return ""
        if magic:
            return bad_length() if self._embedded_event(at + HEADER_SIZE + clen, end,
                                                        _successor(number)) else ""
        plausible = (nxt[1] == _successor(number) and 0 < nxt[3] < MAX_CHANNEL_LENGTH
                     and nxt[4] >= 0)
        return "" if plausible else bad_length()

    def _embedded_event(self, start, stop, number):
        if stop - start < 12:
            return False
        i = self.buf.find(MAGIC_BYTES, start, stop)
        while 0 <= i and i + 12 <= stop:
            if struct.unpack_from(">q", self.buf, i + 4)[0] == number:
                return True
            i = self.buf.find(MAGIC_BYTES, i + 1, stop)
        return False

    def _record(self, at, reason):
        self.damage.append(Damage(at, self.delivered, reason, 0))

    def _resync(self, start):
        expected = _successor(self.last_number) if self.have_number else 0
        i = self.buf.find(MAGIC_BYTES, start)
        while 0 <= i and i + 4 <= self.size:
            h = self._header_at(i)
            if h is not None:
                bad, _ = self._check_event(i, h, True, False, expected, True)
                if not bad:
                    self.pos = i
                    self.damage[-1].resume_offset = i
                    self.resynced = True
                    return True
            i = self.buf.find(MAGIC_BYTES, i + 1)
        self.pos = self.size
        self.damage[-1].resume_offset = self.size
        return False

    def next(self):
        """The next complete Event, or None at the end (or at damage unless skip_damaged)."""
        while not self.stopped and self.pos < self.size:
            at = self.pos
            if self.size - at < HEADER_SIZE:
                bad, channel = (f"truncated: {self.size - at} bytes left, an event header needs "
                                f"{HEADER_SIZE}"), None
            else:
                h = self._header_at(at)
                expected = _successor(self.last_number) if self.have_number else 0
                bad, channel = self._check_event(at, h, True, not self.resynced, expected, True)
            if not bad:
                _m, number, ts, clen, dlen = h
                data_at = at + HEADER_SIZE + clen
                e = Event(number, self.delivered, ts, at, channel,
                          self.buf[data_at:data_at + dlen])
                self.delivered += 1
                self.pos = data_at + dlen
                self.last_number = number
                self.have_number = True
                self.resynced = False
                return e
            self._record(at, bad)
            if not self.skip or not self._resync(at + 1):
                self.stopped = True
                return None
        return None
