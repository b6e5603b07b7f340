"""Reads comanip datasets with every Parquet reader installed in this
Python (pyarrow, polars, duckdb; each optional here, the caller says which
must be present) and fails loudly when one cannot.

    python read.py --require pyarrow[,polars,duckdb] [--sharded ROOT:WHOLE] SIM_DIR IMPORTED_DIR...

For every dataset: each trial file reads with the manifest's row count; a
glob over trials/*.parquet keeps which trial a row came from (the `trial`
column); the key-value metadata carries the trial's manifest entry; every
column chunk has statistics; `t` is exactly k / sample_rate_hz. Across the
datasets: simulated and imported files stack without union_by_name (one
schema, same column order); extra `x_<name>` columns of an import come
after the 37 standard ones, so stacking selects the standard columns.
With `--sharded ROOT:WHOLE`: one glob over `ROOT/*/trials/*.parquet` (the
shard folders of `comanip simulate --shard I/N`, unmerged) gives every
reader the trials and rows of the unsharded run `WHOLE`.
"""
import argparse
import glob
import json
import os
import sys

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print(f"FAIL: {what}", file=sys.stderr)


def manifest(d):
    with open(os.path.join(d, "manifest.json")) as f:
        return json.load(f)


def standard(names):
    """The 37 standard columns (extra x_<name> columns come after them)."""
    return [n for n in names if not n.startswith("x_")]


def files_of(d):
    return sorted(glob.glob(os.path.join(d, "trials", "*.parquet")))


def with_pyarrow(dirs):
    import pyarrow as pa
    import pyarrow.dataset as pads
    import pyarrow.parquet as pq

    print(f"pyarrow {pa.__version__}")
    schemas = []
    for d in dirs:
        m = manifest(d)
        rate = m["sample_rate_hz"]
        for tm in m["trials"]:
            path = os.path.join(d, "trials", tm["id"] + ".parquet")
            t = pq.read_table(path)
            check(t.num_rows == tm["n_samples"], f"pyarrow {path}: rows")
            check(set(t.column("trial").to_pylist()) == {tm["id"]}, f"pyarrow {path}: trial column")
            ts = t.column("t").to_pylist()
            check(all(x == k / rate for k, x in enumerate(ts)), f"pyarrow {path}: t is not k / rate")
            md = pq.ParquetFile(path).metadata
            kv = md.metadata or {}
            entry = json.loads(kv.get(b"comanip.trial", b"{}"))
            check(entry.get("id") == tm["id"], f"pyarrow {path}: key-value metadata comanip.trial")
            check(kv.get(b"comanip.format_version") == b"1", f"pyarrow {path}: comanip.format_version")
            rg = md.row_group(0)
            for c in range(rg.num_columns):
                col = rg.column(c)
                check(col.is_stats_set, f"pyarrow {path}: no statistics for {col.path_in_schema}")
            schemas.append(t.schema)
        # a glob over the files keeps the trial id
        ds = pads.dataset(files_of(d), format="parquet")
        tab = ds.to_table(columns=["trial", "t"])
        ids = set(tab.column("trial").to_pylist())
        check(ids == {tm["id"] for tm in m["trials"]}, f"pyarrow glob {d}: trial ids")
        check(tab.num_rows == sum(tm["n_samples"] for tm in m["trials"]), f"pyarrow glob {d}: rows")
    first = schemas[0]
    std = standard(first.names)
    check(len(std) == 37 and std[:2] == ["trial", "t"], f"pyarrow: standard columns {std}")
    for s in schemas[1:]:
        check(standard(s.names) == std, "pyarrow: standard columns differ between files")
        check(
            [s.field(n).type for n in std] == [first.field(n).type for n in std],
            "pyarrow: column types differ between files",
        )
    everything = [f for d in dirs for f in files_of(d)]
    schema = pa.schema([first.field(n) for n in std])
    tab = pads.dataset(everything, format="parquet", schema=schema).to_table()
    check(tab.num_rows == sum(pq.read_metadata(f).num_rows for f in everything), "pyarrow: stacking")
    # query engines can skip files by statistics: a filter on `trial`
    one = manifest(dirs[0])["trials"][0]["id"]
    sub = pads.dataset(everything, format="parquet", schema=schema).to_table(filter=pads.field("trial") == one)
    check(sub.num_rows == manifest(dirs[0])["trials"][0]["n_samples"], "pyarrow: filter on trial")


def with_polars(dirs):
    import polars as pl

    print(f"polars {pl.__version__}")
    frames = []
    for d in dirs:
        m = manifest(d)
        df = pl.read_parquet(os.path.join(d, "trials", "*.parquet"))
        df = df.select(standard(df.columns))
        check(set(df["trial"].unique().to_list()) == {t["id"] for t in m["trials"]}, f"polars glob {d}: trial ids")
        check(df.height == sum(t["n_samples"] for t in m["trials"]), f"polars glob {d}: rows")
        frames.append(df)
    both = pl.concat(frames, how="vertical")  # no union by name: one schema
    check(both.columns == frames[0].columns, "polars: column order")
    counts = both.group_by("trial").len()
    check(counts.height == sum(len(manifest(d)["trials"]) for d in dirs), "polars: trials after stacking")


def with_duckdb(dirs):
    import duckdb

    print(f"duckdb {duckdb.__version__}")
    con = duckdb.connect()
    globs = [os.path.join(d, "trials", "*.parquet") for d in dirs]
    for d, g in zip(dirs, globs):
        m = manifest(d)
        rows = con.execute(f"select trial, count(*) from read_parquet('{g}') group by trial").fetchall()
        got = dict(rows)
        want = {t["id"]: t["n_samples"] for t in m["trials"]}
        check(got == want, f"duckdb glob {d}: {got} != {want}")
        rate = m["sample_rate_hz"]
        bad = con.execute(
            f"select count(*) from (select t, row_number() over (partition by trial order by t) - 1 as k "
            f"from read_parquet('{g}')) where t <> k / {rate}"
        ).fetchone()[0]
        check(bad == 0, f"duckdb {d}: {bad} rows with t != k / rate")
    # stacking (the standard columns of every file; extras differ by dataset)
    cols = None
    parts = []
    for g in globs:
        names = [r[0] for r in con.execute(f"describe select * from read_parquet('{g}')").fetchall()]
        std = standard(names)
        cols = cols or std
        check(std == cols, f"duckdb: standard columns of {g}")
        parts.append(f"select {', '.join(cols)} from read_parquet('{g}')")
    n = con.execute(f"select count(distinct trial) from ({' union all '.join(parts)})").fetchone()[0]
    check(n == sum(len(manifest(d)["trials"]) for d in dirs), "duckdb: stacking without union_by_name")


def sharded(root, whole, readers):
    """One glob reads a whole sharded study: the same trials and rows as the
    unsharded run, with every required reader."""
    g = os.path.join(root, "*", "trials", "*.parquet")
    want = {t["id"]: t["n_samples"] for t in manifest(whole)["trials"]}
    shards = sorted(glob.glob(os.path.join(root, "*", "manifest.json")))
    check(len(shards) >= 2, f"sharded {root}: {len(shards)} shard folders")
    for name in readers:
        if name == "pyarrow":
            import pyarrow.dataset as pads

            tab = pads.dataset(sorted(glob.glob(g)), format="parquet").to_table(columns=["trial"])
            ids = tab.column("trial").to_pylist()
            got = {i: ids.count(i) for i in set(ids)}
        elif name == "polars":
            import polars as pl

            df = pl.read_parquet(g, columns=["trial"])
            got = dict(df.group_by("trial").len().iter_rows())
        elif name == "duckdb":
            import duckdb

            got = dict(
                duckdb.connect().execute(f"select trial, count(*) from read_parquet('{g}') group by trial").fetchall()
            )
        else:
            continue
        check(got == want, f"{name} one glob over the shards of {root}: {got} != {want}")
        if got == want:
            print(f"{name}: one glob over {len(shards)} shards = the unsharded run ({len(want)} trials)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--require", default="pyarrow")
    ap.add_argument("--sharded", metavar="ROOT:WHOLE")
    ap.add_argument("dirs", nargs="+")
    a = ap.parse_args()
    readers = {"pyarrow": with_pyarrow, "polars": with_polars, "duckdb": with_duckdb}
    for name in a.require.split(","):
        try:
            readers[name](a.dirs)
        except Exception as e:  # a reader that cannot read the files
            check(False, f"{name}: {type(e).__name__}: {e}")
    if a.sharded:
        root, whole = a.sharded.split(":", 1)
        try:
            sharded(root, whole, a.require.split(","))
        except Exception as e:
            check(False, f"sharded: {type(e).__name__}: {e}")
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed", file=sys.stderr)
        sys.exit(1)
    print("all readers read every dataset")


if __name__ == "__main__":
    main()
