"""Bit-level UART synthesis for testing baud and framing detection.

A message stream becomes the line level of a UART transmitter at the true baud
(start bit 0, 8 data bits LSB first, optional parity, stop bits 1, the line
idle high between messages and cycles). A receiver at another baud samples
that line as a UART does: it waits for a falling edge, checks the start bit
at its middle, samples each following bit at its middle (timed from that
edge at the receiver's own bit time), and flags a framing error when the stop
bit reads 0. The byte is delivered anyway, as Linux delivers it in raw mode
(INPCK off), and the receiver looks for the next falling edge after the stop
sample. The result is what a dongle set to the wrong baud would read.
"""
import bisect
import random
import struct


class Line:
    """The line level as a list of transitions (time in s, level after)."""

    def __init__(self):
        self.t = []
        self.level = []
        self.falls = []
        self.now = 0.0
        self.cur = 1

    def _set(self, level):
        if level != self.cur:
            self.t.append(self.now)
            self.level.append(level)
            if level == 0:
                self.falls.append(self.now)
            self.cur = level

    def bits(self, bits, bit_s):
        for b in bits:
            self._set(b)
            self.now += bit_s

    def idle(self, seconds):
        self._set(1)
        self.now += seconds

    def at(self, t):
        i = bisect.bisect_right(self.t, t) - 1
        return self.level[i] if i >= 0 else 1


def char_bits(byte, parity=None, stop_bits=1):
    data = [(byte >> k) & 1 for k in range(8)]
    bits = [0] + data
    if parity == "even":
        bits.append(sum(data) & 1)
    elif parity == "odd":
        bits.append(1 - (sum(data) & 1))
    return bits + [1] * stop_bits


def transmit(messages, baud, msg_gap_bits=(0, 12), cycle_s=None, cycle_len=12, parity=None, stop_bits=1,
             seed=1):
    """messages: list of byte strings (wire frames). Between messages the line
    idles a random number of bit times in msg_gap_bits; every cycle_len
    messages the cycle is padded to cycle_s seconds (when given)."""
    rng = random.Random(seed)
    bit_s = 1.0 / baud
    line = Line()
    cycle_start = 0.0
    for i, m in enumerate(messages):
        for byte in m:
            line.bits(char_bits(byte, parity, stop_bits), bit_s)
        line.idle(rng.randint(*msg_gap_bits) * bit_s)
        if cycle_s is not None and (i + 1) % cycle_len == 0:
            line.idle(max(0.0, cycle_start + cycle_s - line.now))
            cycle_start = line.now
    line.idle(20 * bit_s)
    return line


def receive(line, baud, parity=None, stop_bits=1):
    """Samples the line as a UART at baud. Returns (bytes, framing_errors)."""
    bit_s = 1.0 / baud
    nbits = 9 + (1 if parity else 0)  # start + data (+ parity) before the stop bit
    out = bytearray()
    errors = 0
    t = 0.0
    end = line.now
    while True:
        i = bisect.bisect_left(line.falls, t)
        if i == len(line.falls):
            break
        e = line.falls[i]
        if e + (nbits + 0.5) * bit_s > end:
            break
        if line.at(e + 0.5 * bit_s) != 0:  # a glitch, not a start bit
            t = e + 0.5 * bit_s
            continue
        v = 0
        for k in range(8):
            v |= line.at(e + (1.5 + k) * bit_s) << k
        stop_t = e + (nbits + 0.5) * bit_s
        if line.at(stop_t) != 1:
            errors += 1
        out.append(v)
        t = stop_t
    return bytes(out), errors


def crc16(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def frame(msg, framing):
    if framing == "raw":
        return msg
    body = bytes([20]) + msg
    c = crc16(body)
    return bytes([0xA5, 0x5A]) + body + bytes([c >> 8, c & 0xFF])


def torque_cycles(n_cycles, seed=7):
    """The 0x200 plan as the 2019 client runs it: 0x200 to joints 0x10..0x15,
    then one 0x15 reply from each; positions drift, torques random."""
    rng = random.Random(seed)
    pos = [180.0 + rng.uniform(-30, 30) for _ in range(6)]
    kp = [1000, 1500, 1000, 1750, 1750, 1750]
    msgs = []
    for _ in range(n_cycles):
        for j in range(6):
            tau = rng.uniform(-5, 5)
            word3 = (kp[j] << 16) | (1 << 8)
            msgs.append(struct.pack("<HBBfIfI", 0x200, 0x00, 0x10 + j, pos[j], 0, tau, word3))
        for j in range(6):
            pos[j] += rng.uniform(-0.05, 0.05)
            msgs.append(struct.pack("<HBBffff", 0x15, 0x10 + j, 0x00, rng.uniform(-1, 1), pos[j],
                                    rng.uniform(-10, 10), rng.uniform(-5, 5)))
    return msgs
