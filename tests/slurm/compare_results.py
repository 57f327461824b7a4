#!/usr/bin/python3
"""A merged result file against a plain run's, dataset by dataset.

    compare_results.py MERGED.h5 REFERENCE.h5 [--missing s03,s06]

Every dataset and attribute below /subjects and /provenance of the reference
must be in MERGED with the same value (NaN equal to NaN), and nothing else
(test_batch.expect_same). With --missing, those subjects must instead be in
MERGED as failed groups whose error says no merged file held them, and the
rest must equal the reference. Exit status 1 on the first difference.
"""
import argparse
import os
import sys

import h5py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import test_batch  # noqa: E402  (its collect/expect_same: one definition of "the same file")


def fail(message):
    print("compare_results: FAIL: " + message)
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("merged")
    parser.add_argument("reference")
    parser.add_argument("--missing", default="")
    args = parser.parse_args()
    missing = [s for s in args.missing.split(",") if s]
    if not missing:
        test_batch.expect_same(args.merged, args.reference, os.path.basename(args.merged))
        return
    with h5py.File(args.merged, "r") as f:
        for s in missing:
            group = f["subjects"].get(s)
            if group is None:
                fail("%s: no group for the missing subject %s" % (args.merged, s))
            if group.attrs.get("status") != "failed" or len(group.keys()) != 0:
                fail("%s: missing subject %s is not an empty failed group" % (args.merged, s))
            if "in none of the merged files" not in group.attrs.get("error", ""):
                fail("%s: missing subject %s has error %r" % (args.merged, s, group.attrs.get("error")))
    merged, reference = test_batch.collect(args.merged), test_batch.collect(args.reference)
    kept = lambda items: {n: v for n, v in items.items()  # noqa: E731
                          if not any(n == "subjects/" + s or n.startswith("subjects/%s/" % s) for s in missing)}
    merged, reference = kept(merged), kept(reference)
    # The models only the missing subjects were computed with are in no merged file.
    used = {attrs.get("model_sha256") for name, (attrs, _) in reference.items()
            if name.count("/") == 1 and name.startswith("subjects/")}
    reference = {n: v for n, v in reference.items()
                 if not n.startswith("provenance/models/") or n.split("/")[2] in used}
    # /provenance/model_xml is the model of a file's first subject: when that
    # subject is missing, the merged file's is the first present subject's.
    with h5py.File(args.reference, "r") as f:
        if f["provenance"].attrs["model_sha256"] not in used:
            del merged["provenance/model_xml"], reference["provenance/model_xml"]
    if set(merged) != set(reference):
        fail("objects differ: only merged %s, only reference %s"
             % (sorted(set(merged) - set(reference))[:5], sorted(set(reference) - set(merged))[:5]))
    for name in sorted(reference):
        (attrs_a, value_a), (attrs_b, value_b) = merged[name], reference[name]
        if not name.startswith("provenance") and (
                set(attrs_a) != set(attrs_b)
                or any(not test_batch.equal_values(attrs_a[k], attrs_b[k]) for k in attrs_a)):
            fail("attributes of %s differ" % name)
        if not test_batch.equal_values(value_a, value_b):
            fail("dataset %s differs" % name)
    print("  %s: %s failed as missing, %d other objects equal to the reference"
          % (os.path.basename(args.merged), ",".join(missing), len(reference)))


if __name__ == "__main__":
    main()
