"""
A segmentation, straight to a picture
=====================================

A small label map made here (an organ holding a tumour, beside a vessel that runs head to feet), written as NIfTI
with nibabel and rendered as ``pystipple render labels.nii.gz`` would: the starter scene
shades the focus in colour and stipples the context. Needs the ``volumes`` extra.
"""

import nibabel
import numpy as np

import pystipple as ps

x, y, z = np.mgrid[:48, :48, :48].astype(float)  # array axes i, j, k
organ = ((x - 22) / 16) ** 2 + ((y - 24) / 12) ** 2 + ((z - 24) / 18) ** 2 < 1
tumour = (x - 26) ** 2 + (y - 22) ** 2 + (z - 28) ** 2 < 5.5 ** 2
vessel = (x - 41) ** 2 + (y - 24) ** 2 < 3.2 ** 2
labels = np.zeros(x.shape, np.uint8)
labels[organ] = 1
labels[vessel] = 2
labels[tumour] = 3
affine = np.diag([1.5, 1.5, 1.5, 1.0])  # 1.5 mm voxels; k runs to the head (RAS z)
nibabel.save(nibabel.Nifti1Image(labels, affine), "labels.nii.gz")
(open("labels.txt", "w")  # a label table beside the file names the labels
 .write("1 liver\n2 portal vein\n3 tumour\n"))

ps.render("labels.nii.gz", size=320, output="segmentation.png")
