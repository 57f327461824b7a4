#!/usr/bin/python3
"""Writes the two v7.3 MAT files of mat_reader_test: the same trial stored the way
h5py/hdf5storage store it (MATLAB_class a NULLPAD string) and the way MATLAB stores it
(MATLAB_class a NULLTERM string). Run from this folder: /usr/bin/python3 make_v73_files.py

A v7.3 file is an HDF5 file with a 512-byte user block holding the 128-byte MAT header
(116 bytes of text, 8 of subsystem offset, version 0x0200, endian "IM"). A MATLAB
rows x cols array is an HDF5 dataset [cols][rows] (numpy shape (cols, rows)).
"""
import h5py
import numpy as np

# The trial (mm): two markers, four frames at 100 Hz; every value is exact in binary.
T1 = np.array([[263.5, 520.75, 708.125], [264.5, 521.25, 707.125],
               [265.0625, 522.0, 706.5], [265.75, 522.875, 705.25]])
T2 = np.array([[328.5, 452.25, 675.75], [329.0, 453.0, 675.0],
               [np.nan, np.nan, np.nan], [330.25, 454.5, 673.5]])
TIME = np.array([[0.0, 0.01, 0.02, 0.03]])  # 4 x 1 in MATLAB
RATE = 100.0


def write_header(path, text):
    header = text.encode("ascii").ljust(116, b" ") + b"\0" * 8 + b"\x00\x02IM"
    with open(path, "r+b") as f:
        f.write(header)


def set_class_nullpad(obj, name):
    # What h5py does with a numpy bytes_ value, and so what hdf5storage writes.
    obj.attrs["MATLAB_class"] = np.bytes_(name)


def set_class_nullterm(obj, name):
    # What MATLAB writes: a fixed string of the name's length, NULLTERM padding.
    tid = h5py.h5t.C_S1.copy()
    tid.set_size(len(name))
    tid.set_strpad(h5py.h5t.STR_NULLTERM)
    attr = h5py.h5a.create(obj.id, b"MATLAB_class", tid, h5py.h5s.create(h5py.h5s.SCALAR))
    # Written in its own type: from numpy's NULLPAD "S6" the conversion would drop a letter.
    attr.write(np.array(name.encode("ascii"), dtype="S%d" % len(name)), mtype=tid)


def write_trial(path, set_class, header):
    with h5py.File(path, "w", userblock_size=512, libver="earliest") as f:
        for name, value in (("T1", T1), ("T2", T2), ("time", TIME.T),
                            ("rate", np.array([[RATE]]))):
            d = f.create_dataset(name, data=np.ascontiguousarray(value.T))
            set_class(d, "double")
        units = f.create_dataset("units", data=np.array([[ord("m"), ord("m")]], np.uint16).T)
        set_class(units, "char")
        units.attrs["MATLAB_int_decode"] = np.int32(2)
    write_header(path, header)


write_trial("python_nullpad.mat", set_class_nullpad,
            "MATLAB 7.3 MAT-file, Platform: POSIX, Created on: Tue Dec 15 2026 "
            "HDF5 schema 1.00 .")
write_trial("matlab_nullterm.mat", set_class_nullterm,
            "MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Tue Dec 15 2026 "
            "HDF5 schema 1.00 .")
