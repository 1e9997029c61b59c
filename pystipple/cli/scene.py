"""``pystipple scene init``: write a starter scene for a segmentation."""

import argparse
import sys

DESCRIPTION = """\
Write a starter scene file for SEGMENTATION: a TotalSegmentator folder of masks, a 3D
Slicer .seg.nrrd, a label map (.nii, .nii.gz, .nrrd, .mrc with --spacing) with the names
its file records (TotalSegmentator's multilabel header, an nnU-Net dataset.json beside it)
or those of --labels, a DICOM RT structure set or SEG, or a DICOM study folder (a CT
series with them: ROI names, colours and types; targets are the focus, EXTERNAL the
skin). Every structure is outlined and toned from its shape; tumours, lesions,
nodules, cysts and metastases are the focus (shaded in colour), the rest is drawn by body
system: organs as dots on their colour, arteries red, veins blue, bones a light stipple,
muscles faint. Past 30 labels, vertebrae, rib cage, other bones, arteries, veins and
muscles are one structure each and other names differing only by side or number are
merged. Colours from the file, else usual ones, else distinct hues; the camera looks from
the front with the whole segmentation in frame. The scene renders as written:
pystipple render scene.toml -o out.png"""

EPILOG = """\
examples:
  pystipple scene init segmentations/ --ct ct.nii.gz -o scene.toml
  pystipple scene init Segmentation.seg.nrrd -o scene.toml
  pystipple scene init atlas.nii.gz --labels atlas.txt -o atlas.toml
"""


def register(sub):
    p = sub.add_parser("scene", help="write a starter scene for a segmentation",
                       description="Scene file tools.")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    init = actions.add_parser("init", help="write a starter scene for a segmentation",
                              description=DESCRIPTION, epilog=EPILOG,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    init.add_argument("segmentation", metavar="SEGMENTATION",
                      help="mask folder, .seg.nrrd, label map (.nii, .nii.gz, .nrrd, .mrc "
                           "with --spacing), DICOM RT structure set or segmentation (.dcm), "
                           "or a DICOM study folder")
    # start-up: the command line loads this only for its command
    from .input_options import add_reading_options

    add_reading_options(init)
    init.add_argument("--ct", metavar="IMAGE",
                      help="intensity image (NIfTI, NRRD, DICOM folder) for a bone threshold "
                           "surface")
    init.add_argument("--labels", metavar="TABLE",
                      help="label table: ITK-SNAP, FreeSurfer LUT, Slicer .ctbl, CSV, 'id name' "
                           "text or TOML (default: the names the file records)")
    init.add_argument("-o", "--output", required=True, metavar="SCENE.toml",
                      help="scene file to write")
    init.add_argument("--force", action="store_true", help="replace an existing scene file")
    init.set_defaults(run=run)
    return p


def run(args):
    # start-up: the command line loads this only for its command
    from ..scene.starter import write_starter_scene

    count = write_starter_scene(args.segmentation, args.output, ct=args.ct,
                                labels=args.labels, force=args.force, spacing=args.spacing,
                                series=args.series)
    print(f"wrote {args.output} ({count} structures)", file=sys.stderr)
    return 0
