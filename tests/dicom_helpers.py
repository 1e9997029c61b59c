"""DICOM test data written by the formats' own writers: a CT series with pydicom, structure
sets with rt-utils, segmentations with highdicom."""

import numpy as np


def write_ct(folder, hu, origin, row_dir=(1, 0, 0), col_dir=(0, 1, 0), spacing=(1.0, 1.0),
             slice_step=1.0, order=None, frame=None, study=None, preamble=True, syntax=None,
             patient="PHANTOM"):
    """A CT series of ``hu[col, row, k]`` (Hounsfield), slice k at ``origin + k *
    slice_step * (row_dir x col_dir)``; ``spacing``: (row, column) spacing as PixelSpacing
    states it.  Returns the series' UIDs (series, frame, study)."""
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian, generate_uid

    folder.mkdir(parents=True, exist_ok=True)
    series, frame, study = generate_uid(), frame or generate_uid(), study or generate_uid()
    row_dir, col_dir = np.asarray(row_dir, float), np.asarray(col_dir, float)
    normal = np.cross(row_dir, col_dir)
    count = hu.shape[2]
    # files and instance numbers in writing order: ``order`` reversed puts the top slice first
    for n, k in enumerate(range(count) if order is None else order):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CTImageStorage
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = syntax or ExplicitVRLittleEndian
        ds = Dataset()
        ds.file_meta = meta
        ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, meta.MediaStorageSOPInstanceUID
        ds.Modality, ds.SeriesInstanceUID, ds.StudyInstanceUID = "CT", series, study
        ds.FrameOfReferenceUID = frame
        ds.PatientID, ds.PatientName = patient, patient
        ds.StudyDate, ds.StudyTime, ds.AccessionNumber, ds.StudyID = "20260101", "120000", "1", "1"
        ds.ReferringPhysicianName, ds.PatientBirthDate, ds.PatientSex = "", "", "O"
        ds.SeriesNumber, ds.InstanceNumber = 1, n + 1
        ds.Manufacturer = "pystipple tests"
        ds.ImagePositionPatient = [float(v) for v in np.asarray(origin) + k * slice_step * normal]
        ds.ImageOrientationPatient = [float(v) for v in list(row_dir) + list(col_dir)]
        ds.PixelSpacing = [float(spacing[0]), float(spacing[1])]
        ds.SliceThickness = float(slice_step)
        plane = np.ascontiguousarray(hu[:, :, k].T)  # (rows, columns)
        ds.Rows, ds.Columns = plane.shape
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
        ds.RescaleSlope, ds.RescaleIntercept = 1.0, -1024.0
        ds.PixelData = (plane + 1024).astype("<i2").tobytes()
        if syntax is not None and syntax.is_compressed:
            from pydicom.encaps import encapsulate

            ds.PixelData = encapsulate([b"\xff\xd8not really compressed\xff\xd9"])
        path = folder / f"CT{n:04d}.dcm"
        ds.save_as(str(path), enforce_file_format=preamble)
    return series, frame, study


def write_rtstruct(ct_folder, path, masks, colors=None, types=None):
    """An RTSTRUCT by rt-utils on the series in ``ct_folder``; ``masks``: name -> bool array
    indexed [column, row, slice in slice order] (pystipple's order); ``types``: name ->
    RTROIInterpretedType."""
    from rt_utils import RTStructBuilder

    rt = RTStructBuilder.create_new(dicom_series_path=str(ct_folder))
    for n, (name, mask) in enumerate(masks.items()):
        color = (colors or {}).get(name)
        rt.add_roi(mask=np.ascontiguousarray(np.transpose(mask, (1, 0, 2))), name=name,
                   color=list(color) if color else None)
    for item in rt.ds.RTROIObservationsSequence:
        name = next(r.ROIName for r in rt.ds.StructureSetROISequence
                    if r.ROINumber == item.ReferencedROINumber)
        item.RTROIInterpretedType = (types or {}).get(name, "ORGAN")
    rt.save(str(path))
    return rt


def ct_datasets(folder):
    import pydicom

    return sorted((pydicom.dcmread(str(p)) for p in sorted(folder.glob("CT*.dcm"))),
                  key=lambda d: float(np.dot(np.cross(np.asarray(d.ImageOrientationPatient[:3], float),
                                                      np.asarray(d.ImageOrientationPatient[3:], float)),
                                             np.asarray(d.ImagePositionPatient, float))))


def write_seg(ct_folder, path, masks, colors=None, fractional=False, sparse=True,
              categories=None):
    """A DICOM SEG by highdicom on the series in ``ct_folder``; ``masks``: name -> bool (or
    float for ``fractional``) array indexed [column, row, slice in slice order]."""
    import highdicom as hd
    from pydicom.sr.codedict import codes

    sources = ct_datasets(ct_folder)
    descriptions, stack = [], []
    for n, (name, mask) in enumerate(masks.items(), 1):
        rgb = (colors or {}).get(name)
        kwargs = {}
        if rgb is not None:
            kwargs["display_color"] = hd.color.CIELabColor.from_rgb(*rgb)
        category, kind = (categories or {}).get(name, (codes.SCT.Tissue, codes.SCT.Organ))
        descriptions.append(hd.seg.SegmentDescription(
            segment_number=n, segment_label=name, segmented_property_category=category,
            segmented_property_type=kind,
            algorithm_type=hd.seg.SegmentAlgorithmTypeValues.MANUAL, **kwargs))
        stack.append(np.transpose(mask, (2, 1, 0)))  # frames, rows, columns
    pixels = np.stack(stack, axis=-1)
    if not fractional:
        pixels = pixels.astype(bool)
    seg = hd.seg.Segmentation(
        source_images=sources, pixel_array=pixels.astype(np.float32 if fractional else np.uint8),
        segmentation_type=hd.seg.SegmentationTypeValues.FRACTIONAL if fractional
        else hd.seg.SegmentationTypeValues.BINARY,
        segment_descriptions=descriptions, series_instance_uid=hd.UID(), series_number=2,
        sop_instance_uid=hd.UID(), instance_number=1, manufacturer="pystipple tests",
        manufacturer_model_name="tests", software_versions="1", device_serial_number="1",
        omit_empty_frames=sparse)
    seg.save_as(str(path))
    return seg


def rotation(axis, degrees):
    """The rotation matrix about ``axis`` by ``degrees``."""
    a = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    t = np.radians(degrees)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * (k @ k)


def mask_of(volume, label):
    """The voxels of ``label`` in a Volume or LayeredVolume read from DICOM."""
    if hasattr(volume, "segments") and volume.segments:
        return volume.mask([label])
    return np.asarray(volume.data) == label


def grid_points(shape):
    """Index coordinates (column, row, slice) of every voxel of ``shape``."""
    return np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1)


def small_study(folder, order=None, row_dir=(1, 0, 0), col_dir=(0, 1, 0), origin=(-20, -18, 100)):
    """A 36 x 32 x 14 CT (2 mm slices) of a cylinder body, with masks: a ball (GTV), a small
    ball at the patient's left (a marker organ), a ring with a hole (even-odd nesting) and
    the body (EXTERNAL).  Returns (hu, masks)."""
    shape = (36, 32, 14)
    c, r, k = np.moveaxis(grid_points(shape), -1, 0)
    body = ((c - 18) ** 2 + (r - 16) ** 2 < 14 ** 2) & (k > 0) & (k < 13)
    hu = np.where(body, 40.0, -1000.0)
    masks = {
        "GTV": (c - 16) ** 2 + (r - 16) ** 2 + ((k - 7) * 2) ** 2 < 6 ** 2,
        "Kidney": (c - 27) ** 2 + (r - 16) ** 2 + ((k - 7) * 2) ** 2 < 3 ** 2,
        "Ring": ((c - 16) ** 2 + (r - 16) ** 2 < 9 ** 2) & ((c - 16) ** 2 + (r - 16) ** 2 > 5 ** 2)
        & (k >= 3) & (k <= 4),
        "Body": body,
    }
    write_ct(folder, hu, origin=origin, row_dir=row_dir, col_dir=col_dir, slice_step=2.0,
             order=order)
    return hu, masks


def add_roi(path, name, geometric_type, contours, interpreted="MARKER", out=None):
    """Add an ROI of ``contours`` (lists of (x, y, z) points, mm) of ``geometric_type`` to
    the structure set at ``path`` (written to ``out``, default in place); returns its
    number."""
    import pydicom
    from pydicom.dataset import Dataset
    from pydicom.sequence import Sequence

    ds = pydicom.dcmread(str(path))
    number = max(int(r.ROINumber) for r in ds.StructureSetROISequence) + 1
    roi = Dataset()
    roi.ROINumber, roi.ROIName = number, name
    roi.ReferencedFrameOfReferenceUID = ds.StructureSetROISequence[0].ReferencedFrameOfReferenceUID
    roi.ROIGenerationAlgorithm = "MANUAL"
    ds.StructureSetROISequence.append(roi)
    item = Dataset()
    item.ReferencedROINumber, item.ROIDisplayColor = number, [255, 255, 0]
    item.ContourSequence = Sequence()
    for points in contours:
        c = Dataset()
        c.ContourGeometricType = geometric_type
        c.NumberOfContourPoints = len(points)
        c.ContourData = [float(v) for p in points for v in p]
        item.ContourSequence.append(c)
    ds.ROIContourSequence.append(item)
    obs = Dataset()
    obs.ObservationNumber, obs.ReferencedROINumber = number, number
    obs.RTROIInterpretedType, obs.ROIInterpreter = interpreted, ""
    ds.RTROIObservationsSequence.append(obs)
    ds.save_as(str(out or path))
    return number


def edit_contours(path, change, out=None):
    """Rewrite every ContourData of the structure set at ``path`` through ``change`` (an
    (N, 3) array of points -> (M, 3) array)."""
    import pydicom

    ds = pydicom.dcmread(str(path))
    for item in ds.ROIContourSequence:
        for c in getattr(item, "ContourSequence", []):
            points = change(np.asarray(c.ContourData, dtype=float).reshape(-1, 3))
            c.ContourData = [float(v) for v in points.ravel()]
            c.NumberOfContourPoints = len(points)
    ds.save_as(str(out or path))
