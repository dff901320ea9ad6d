"""A write-only stream as a pipe is: no seek, no tell, and each write may take part of what it
is given (at most `most` bytes; None: all)."""
import io


class Trickle(io.RawIOBase):
    def __init__(self, most=None):
        self.data, self.most = bytearray(), most

    def writable(self):
        return True

    def write(self, b):
        b = bytes(b)[:self.most]
        self.data += b
        return len(b)
