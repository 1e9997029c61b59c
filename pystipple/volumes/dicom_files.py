"""DICOM files as pydicom reads them: which files are DICOM, what each holds, and errors.

A file is DICOM when it carries the "DICM" preamble, or, as some exporters
write it, starts straight with the data set (read with ``force``) and names
its SOP class.  Pixel data in a transfer syntax no installed decoder reads
is one line saying which pip package decodes it.
"""

from functools import lru_cache
from pathlib import Path

from ..errors import InputError
from ..extras import require

# Modalities that are no image slices of a series.
NON_IMAGE_MODALITIES = ("SEG", "RTSTRUCT", "RTPLAN", "RTDOSE", "RTRECORD", "SR", "KO", "PR")
# Transfer syntax UID prefix -> the pip packages that decode it with pydicom.
DECODERS = (
    ("1.2.840.10008.1.2.4.5", "pylibjpeg pylibjpeg-libjpeg"),     # JPEG baseline, extended
    ("1.2.840.10008.1.2.4.57", "pylibjpeg pylibjpeg-libjpeg"),    # JPEG lossless
    ("1.2.840.10008.1.2.4.70", "pylibjpeg pylibjpeg-libjpeg"),
    ("1.2.840.10008.1.2.4.8", "pyjpegls (or pylibjpeg pylibjpeg-libjpeg)"),  # JPEG-LS
    ("1.2.840.10008.1.2.4.9", "pylibjpeg pylibjpeg-openjpeg"),    # JPEG 2000
    ("1.2.840.10008.1.2.4.20", "pylibjpeg pylibjpeg-openjpeg"),   # HTJ2K
    ("1.2.840.10008.1.2.5", "pylibjpeg pylibjpeg-rle"),           # RLE
)


def _starts_like_a_data_set(head):
    """The first bytes of a file without preamble: a group 0002 or 0008 element, little
    endian, as a data set written without its preamble begins."""
    return len(head) >= 8 and head[:2] in (b"\x02\x00", b"\x08\x00") and head[3:4] == b"\x00"


def dicom_files(folder):
    """Files of ``folder`` that are DICOM: the preamble ("DICM" at byte 128), or a data set
    written without it."""
    out = []
    for path in sorted(Path(folder).iterdir()):
        if not path.is_file() or path.stat().st_size < 8:
            continue
        with open(path, "rb") as fh:
            head = fh.read(132)
        if head[128:132] == b"DICM" or _starts_like_a_data_set(head):
            out.append(path)
    return out


def read_dataset(path, stop_before_pixels=False):
    """One DICOM file as a pydicom Dataset (with or without the preamble), or an InputError
    naming the file."""
    pydicom = require("pydicom", "reading DICOM files")
    try:
        ds = pydicom.dcmread(str(path), force=True, stop_before_pixels=stop_before_pixels)
    except Exception as exc:  # pydicom raises InvalidDicomError, struct errors and others
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise InputError(f"cannot read the DICOM file: {first}", path, "data") from None
    if "SOPClassUID" not in ds and "Modality" not in ds:
        raise InputError("not a DICOM file: no 'DICM' preamble and no SOP class in the data",
                         path, "SOPClassUID")
    meta = ds.file_meta if getattr(ds, "file_meta", None) is not None else None
    if meta is None or "TransferSyntaxUID" not in meta:
        # written without file meta: the encoding pydicom found is the transfer syntax
        from pydicom.dataset import FileMetaDataset
        from pydicom.uid import ExplicitVRLittleEndian, ImplicitVRLittleEndian  # the volumes extra

        if meta is None:
            ds.file_meta = meta = FileMetaDataset()
        implicit = getattr(ds, "is_implicit_VR", True)
        encoding = getattr(ds, "original_encoding", None)
        if encoding is not None:
            implicit = encoding[0]
        meta.TransferSyntaxUID = ImplicitVRLittleEndian if implicit else ExplicitVRLittleEndian
    return ds


def check_decodable(ds, path):
    """An InputError naming the transfer syntax and the pip package when no installed
    decoder reads ``ds``'s pixel data."""
    from pydicom.pixels import get_decoder  # the volumes extra

    uid = ds.file_meta.TransferSyntaxUID
    try:
        available = get_decoder(uid).is_available
    except (NotImplementedError, ValueError, KeyError):
        available = False
    if not available:
        raise InputError(f"cannot decode pixel data compressed as {_syntax(uid)}: "
                         f"{_install_hint(uid)}", path, "TransferSyntaxUID")


def decode_error(exc, ds, path):
    """The InputError for a pixel decoding failure (one line: pydicom's message may run
    over several, one per decoder it tried)."""
    uid = ds.file_meta.TransferSyntaxUID
    first = (str(exc).strip().splitlines() or [type(exc).__name__])[0].rstrip(":")
    if uid.is_compressed:
        return InputError(f"cannot decode pixel data compressed as {_syntax(uid)} ({first}): "
                          f"{_install_hint(uid)}", path, "TransferSyntaxUID")
    return InputError(f"cannot decode the pixel data ({_syntax(uid)}): {first}", path,
                      "PixelData")


def _syntax(uid):
    return f"{uid.name} {uid}" if uid.name != str(uid) else str(uid)


def _install_hint(uid):
    packages = next((p for prefix, p in DECODERS if str(uid).startswith(prefix)), None)
    if packages is None:
        return "pip install python-gdcm may decode it"
    return f"pip install {packages} decodes it (or python-gdcm)"


def dicom_kind(path):
    """The Modality of a DICOM file (``CT``, ``RTSTRUCT``, ``SEG``, ...) read from its first
    elements only, or None for a file that is no DICOM."""
    path = Path(path)
    try:
        stat = path.stat()
    except OSError:
        return None
    return _kind(str(path), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=4096)
def _kind(path, _mtime, size):
    if size < 8:
        return None
    with open(path, "rb") as fh:
        head = fh.read(132)
    if head[128:132] != b"DICM" and not _starts_like_a_data_set(head):
        return None
    require("pydicom", "reading DICOM files")
    from pydicom.filereader import read_partial  # the volumes extra

    try:
        with open(path, "rb") as fh:
            ds = read_partial(fh, stop_when=lambda tag, vr, length: tag > 0x00080060,
                              force=True)
    except Exception:  # not parseable: the reader says why when it is read
        return None
    modality = str(getattr(ds, "Modality", "") or "").upper()
    if not modality and "SOPClassUID" not in ds:
        return None
    return modality or "OT"
