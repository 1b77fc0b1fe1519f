#!/usr/bin/env python3
"""Writes the malformed-input fixtures of this folder from the real VLP-16 capture.

Each file is one hostile input. `.bin` files are single UDP payloads fed to the VLP-16 stream on
the data port (or the position port when the name starts with `position_`); `.pcap` files go
through the pcap reader. EXPECTED lists what each must produce: a counted drop by reason, or a
clear error. Run it from this folder; the output is deterministic.
"""
import random
import struct

rng = random.Random(20261214)
src = open("../vlp16_real_84packets.pcap", "rb").read()
GLOBAL = src[:24]
first_hdr = src[24:40]
ts, us, cap, ln = struct.unpack("<IIII", first_hdr)
frame = src[40:40 + cap]
payload = bytearray(frame[42:])
assert len(payload) == 1206

expected = []


def put(name, data, outcome):
    open(name, "wb").write(bytes(data))
    expected.append(f"{name} {outcome}")


put("short.bin", payload[:1205], "wrong_size")
put("long.bin", payload + b"\0", "truncated")
put("empty.bin", b"", "wrong_size")
p = bytearray(payload); p[500] = 0x00; p[501] = 0x00
put("bad_block_flag.bin", p, "bad_block_flag")
p = bytearray(payload); struct.pack_into("<H", p, 702, 36000)
put("bad_azimuth_range.bin", p, "bad_azimuth")
p = bytearray(payload); struct.pack_into("<H", p, 702, (struct.unpack_from("<H", p, 602)[0] + 9000) % 36000)
put("bad_azimuth_jump.bin", p, "bad_azimuth")
p = bytearray(payload); struct.pack_into("<I", p, 1200, 3600000000)
put("bad_timestamp.bin", p, "bad_timestamp")
p = bytearray(payload); p[1204] = 0x40
put("bad_return_mode.bin", p, "bad_return_mode")
p = bytearray(payload); p[1205] = 0x21
put("hdl32e_product.bin", p, "unsupported_product")
put("garbage.bin", bytes(rng.getrandbits(8) for _ in range(1206)), "any_error")
put("zeros.bin", bytes(1206), "any_error")
put("ones.bin", b"\xff" * 1206, "any_error")
pos = bytearray(512); struct.pack_into("<I", pos, 198, 1000); pos[202] = 7
put("position_bad_pps.bin", pos, "bad_position")
pos = bytearray(512); struct.pack_into("<I", pos, 198, 1000); pos[202] = 2; pos[206:210] = b"$GP\x01"
put("position_binary_nmea.bin", pos, "bad_position")
put("position_short.bin", pos[:100], "wrong_size")


def pcap(linktype, records, snap=65535):
    out = bytearray(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, snap, linktype))
    for data, orig in records:
        out += struct.pack("<IIII", ts, us, len(data), orig) + data
    return out


put("truncated_record.pcap", pcap(1, [(frame, len(frame))])[:-300], "error")
put("snaplen_cut.pcap", pcap(1, [(frame[:600], len(frame))]), "truncated")
put("wrong_linktype.pcap", pcap(189, [(frame, len(frame))]), "open_error")
put("not_a_pcap.pcap", b"this is not a capture file at all\n" * 4, "open_error")
bad_ihl = bytearray(frame); bad_ihl[14] = 0x4F
put("bad_ip_header_length.pcap", pcap(1, [(bad_ihl, len(bad_ihl))]), "malformed")
bad_len = bytearray(frame); struct.pack_into(">H", bad_len, 38, 4000)
put("bad_udp_length.pcap", pcap(1, [(bad_len, len(bad_len))]), "malformed")
ipv6 = bytearray(frame); struct.pack_into(">H", ipv6, 12, 0x86DD)
put("ipv6_ethertype.pcap", pcap(1, [(ipv6, len(ipv6))]), "filtered")
put("tiny_frame.pcap", pcap(1, [(frame[:10], 10)]), "malformed")
open("EXPECTED", "w").write("\n".join(expected) + "\n")
