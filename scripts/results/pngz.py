# Lossless PNG re-encode: the same pixels and filters, IDAT recompressed by zlib at level 9.
import sys, struct, zlib
def recompress(src, dst):
    b = open(src, 'rb').read()
    assert b[:8] == b'\x89PNG\r\n\x1a\n'
    pos, chunks, idat = 8, [], b''
    while pos < len(b):
        n, = struct.unpack('>I', b[pos:pos+4]); t = b[pos+4:pos+8]; d = b[pos+8:pos+8+n]
        pos += 12 + n
        if t == b'IDAT': idat += d; 
        else: chunks.append((t, d))
    raw = zlib.decompress(idat)
    z = zlib.compress(raw, 9)
    out = bytearray(b[:8])
    def put(t, d):
        out.extend(struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff))
    for t, d in chunks:
        if t == b'IEND': put(b'IDAT', z)
        put(t, d)
    open(dst, 'wb').write(out)
    return len(b), len(out)
if __name__ == "__main__":
  for s, d in zip(sys.argv[1::2], sys.argv[2::2]):
      print(d, *recompress(s, d))
