"""MP4 (H.264) and WebM (VP9) streamed frame by frame through PyAV: libav in-process,
from the FFmpeg build inside its wheel (nothing for the user to install)."""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from ..errors import SkinrenderError
from .atomic import cannot_write, check_not_folder, discard, publish, temporary_beside
from .background import BackgroundWriter


@dataclass(frozen=True)
class VideoFormat:
    """How one suffix is written: container, encoder, its CRF scale and options."""

    container: str
    codec: str
    label: str
    max_crf: int
    default_crf: int
    even_size: bool                       # H.264 cannot code an odd size in 4:2:0
    encoder_options: dict = field(default_factory=dict)
    container_options: dict = field(default_factory=dict)


# libavformat's bitexact flag: the muxers write nothing random or of the moment (the
# Matroska muxer's random SegmentUID and TrackUID, 16 bytes that differed every run; the
# muxer's version string), so that the same frames give the same file.
BITEXACT = {"fflags": "+bitexact"}

VIDEO_FORMATS = {
    # yuv420p High profile: what every browser and phone plays. moov before mdat
    # (+faststart) so that playback starts before the whole file has arrived. On renders
    # "veryfast" costs 0.6 of "medium" for the same size and 0.6 dB less (see README).
    # One x264 thread: with more, the same frames sometimes encoded differently from run
    # to run; the encoder runs beside the renderer anyway, which needs the cores.
    ".mp4": VideoFormat("mp4", "libx264", "H.264", 51, 20, True,
                        {"preset": "veryfast", "threads": "1"},
                        {"movflags": "+faststart", **BITEXACT}),
    # Constant quality (b=0). The realtime deadline at speed 8 costs a quarter of "good"
    # on renders, at the same PSNR and 1.5 times the (small) size.
    ".webm": VideoFormat("webm", "libvpx-vp9", "VP9", 63, 32, False,
                         {"b": "0", "deadline": "realtime", "cpu-used": "8", "row-mt": "1"},
                         dict(BITEXACT)),
}


def video_format(path: str | os.PathLike) -> VideoFormat | None:
    return VIDEO_FORMATS.get(os.path.splitext(os.fspath(path))[1].lower())


def check_video_size(path: str | os.PathLike, width: int, height: int) -> None:
    """An H.264 MP4 needs an even width and height (yuv420p halves the chroma planes)."""
    spec = video_format(path)
    if spec is not None and spec.even_size and (width % 2 or height % 2):
        raise SkinrenderError(f"{path}: {spec.label} in yuv420p needs an even width and "
                              f"height, not {width}x{height} (try "
                              f"{width + width % 2}x{height + height % 2}, or a .webm)")


class VideoWriter(BackgroundWriter):
    """A video written as frames arrive: memory stays flat in the number of frames.

    Frame k has the timestamp k/fps exactly: the stream's time base is 1/fps, for any
    rational fps (a float is taken as the exact rational it is; the CLI passes what was
    typed, see README). Colours are converted with BT.709 in limited range and tagged so.
    Written under a temporary name and renamed at close, like every output.
    """

    def __init__(self, path: str | os.PathLike, fps: float | Fraction, crf: int | None = None,
                 background: bool = True):
        self.spec = video_format(path)
        if self.spec is None:
            raise ValueError(f"{path}: not a .mp4 or .webm name")
        self.rate = Fraction(fps)
        if self.rate <= 0:
            raise ValueError(f"fps must be positive, not {fps}")
        self.crf = self.spec.default_crf if crf is None else int(crf)
        if not 0 <= self.crf <= self.spec.max_crf:
            raise ValueError(f"crf for {self.spec.label} is 0..{self.spec.max_crf}, not {crf}")
        check_not_folder(path)
        self._tmp = temporary_beside(path)
        self._file = None
        try:
            # Our own file, not a name for libav to open: libav closes what it opened
            # only once the header is written, so a disk full before that (or a failed
            # trailer) kept the deleted file open, and its space taken, for the life of
            # the process (a batch worker's). Unbuffered: each write fails when it fails.
            self._file = open(self._tmp, "w+b", buffering=0)
            self._container = _open_container(self._file, self.spec)
        except OSError as e:
            self._close_file()
            discard(self._tmp)
            raise cannot_write(path, e) from None
        self._stream = None
        self._count = 0
        super().__init__(path, background)

    def _write_frame(self, frame: np.ndarray) -> None:
        with self._libav_errors():
            self._encode(frame)

    def _encode(self, frame: np.ndarray) -> None:
        import av

        height, width = frame.shape[:2]
        if self._stream is None:
            check_video_size(self.path, width, height)
            self._stream = self._add_stream(width, height)
        elif (width, height) != (self._stream.width, self._stream.height):
            raise SkinrenderError(f"{self.path}: frame {self._count} is {width}x{height}, "
                                  f"not {self._stream.width}x{self._stream.height}")
        image = av.VideoFrame.from_ndarray(np.ascontiguousarray(frame), format="rgb24")
        image = image.reformat(format="yuv420p", dst_colorspace="ITU709",
                               dst_color_range="MPEG")
        image.pts = self._count
        self._mux(self._stream.encode(image))
        self._count += 1

    def _add_stream(self, width: int, height: int):
        stream = self._container.add_stream(self.spec.codec, rate=self.rate)
        stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
        stream.time_base = 1 / self.rate
        stream.options = {**self.spec.encoder_options, "crf": str(self.crf)}
        context = stream.codec_context
        # BT.709 primaries, transfer and matrix (1), limited "tv" range (1), as converted.
        context.color_primaries = context.color_trc = context.colorspace = 1
        context.color_range = 1
        return stream

    def _mux(self, packets) -> None:
        for packet in packets:
            self._container.mux(packet)

    def _finish(self) -> None:
        try:
            if self._stream is None:
                raise SkinrenderError(f"{self.path}: no frames to write")
            with self._libav_errors():
                self._mux(self._stream.encode(None))          # flush the encoder
                self._container.close()
            self._close_file()
        except BaseException:
            self._discard()
            raise
        publish(self._tmp, self.path)

    def _discard(self) -> None:
        with contextlib.suppress(Exception):
            self._container.close()
        self._close_file()
        discard(self._tmp)

    def _close_file(self) -> None:
        if self._file is not None:
            with contextlib.suppress(OSError):
                self._file.close()

    @contextlib.contextmanager
    def _libav_errors(self):
        """libav's errors (av.FFmpegError) as one-line SkinrenderErrors."""
        import av

        try:
            yield
        except av.FFmpegError as e:
            raise SkinrenderError(f"{self.path}: cannot write: {e.strerror or e}") from None
        except OSError as e:
            raise cannot_write(self.path, e) from None


def _open_container(file, spec: VideoFormat):
    """A libav output container writing to ``file`` (an open binary file: readable and
    seekable too, as MP4's faststart reads back what it wrote)."""
    import av

    # A file has no suffix to guess from (and the temporary name ends .tmp): the format
    # is named.
    return av.open(file, "w", format=spec.container, options=dict(spec.container_options))
