"""Thesis Tables 6.2–6.13 as printed (chapter 6 of Lathuilière 2018), transcribed.

Tables 6.2–6.10 give, per problem and variant, the 95 % interval of the median test MAE with
the marks of §6.4.1 and the intervals of the train, validation and test MSE; the tables with two
networks (6.2, 6.8, 6.9, 6.10) have both side by side, with "-" where a variant does not apply.
The cells are kept as printed, as text (``"[3.66 3.79]***"``; the circles as ``°``).

Two things of the extracted text are restored here, and said where:

- the overlined B̄N (no batch normalisation) of Table 6.2 and the ResNet-50 row of Table 6.1 lost
  its bar: in Table 6.2 the first row of each problem is B̄N (VGG-16's baseline is BN and its
  Biwi baseline, [3.66 3.79], is the second row; ResNet-50's baseline is B̄N and its Biwi
  baseline, [3.60 3.71] in Table 6.5, is the first row);
- Parse's four α rows of Table 6.10 lost the bar that tells the two pairs apart. §6.6 describes
  first the resizing to 224 × 224 *without* keeping the aspect ratio, then the same padding
  after a resizing that *keeps* it, and the rows follow that order: rows 1–2 are written
  ``squash-muPad``/``squash-0Pad`` here, rows 3–4 ``keep-muPad``/``keep-0Pad``. (Table 6.12
  names VGG-16's best "α-0Pad" and worst "α-μPad", which rows 4 and 1 are.)

Tables 6.11–6.13 compare with published methods: those rows are the numbers of the respective
papers as the thesis quotes them (``quoted``); the thesis's own rows are "median/best" over five
runs of the worst and best pre-processing per network.
"""

from __future__ import annotations

import re

import pandas as pd

__all__ = [
    "MSE_COLUMNS",
    "PUBLISHED",
    "THESIS_TABLES",
    "interval",
    "thesis_table",
]

MSE_COLUMNS = ("MAE test", "MSE train", "MSE valid", "MSE test")

# One table: a header line "networks: vgg16 resnet50" or "networks: vgg16", then one line per
# (problem, variant) with the 4 cells of the first network; a line "| ..." holds the second's.
_RAW = {
    "table_6_2": """networks: vgg16 resnet50
biwi none [5.04 5.23]°° [2.52 2.56] [20.68 21.45] [35.68 37.81]
    | [3.60 3.71]*** [1.25 1.27] [21.49 22.25] [17.15 18.14]
biwi BN [3.66 3.79]*** [4.33 4.41] [12.18 12.56] [18.77 20.20]
    | [4.59 4.69] [2.18 2.22] [22.93 23.63] [28.56 30.07]
biwi BNB [4.63 4.76] [8.11 8.29] [16.69 17.32] [30.49 32.57]
    | - - - -
fld none [3.67 3.90] [21.19 21.45] [22.26 22.76] [19.70 22.25]
    | [1.96 2.05] [5.21 5.25] [6.85 6.95] [5.79 6.39]
fld BN [2.61 2.76]*** [9.43 9.54] [10.77 11.03] [10.55 11.62]
    | [1.92 2.01] [4.81 4.86] [6.83 6.94] [5.70 6.34]
fld BNB [15.53 16.65]°°° [300.3 304.5] [300.4 307.7] [326.9 369.4]
    | - - - -
parse none [6.54 7.17] [9.50 9.68] [56.74 57.96] [69.12 84.83]
    | [4.86 5.68]*** [0.64 0.64] [29.40 30.21] [43.58 55.71]
parse BN [4.90 5.59]*** [2.38 2.41] [27.74 28.48] [41.35 52.13]
    | [5.72 6.25] [0.89 0.89] [36.24 37.22] [55.57 69.71]
parse BNB [11.20 12.68]°°° [152.2 154.0] [142.9 146.2] [184.9 238.1]
    | - - - -""",
    "table_6_3": """networks: vgg16
biwi 00 [4.47 4.60]°°° [6.34 6.45] [14.42 14.91] [28.80 30.98]
biwi 01 [3.56 3.67] [3.35 3.40] [12.00 12.40] [17.52 18.54]
biwi 10 [3.66 3.79] [4.33 4.41] [12.18 12.56] [18.77 20.20]
biwi 11 [3.37 3.48]*** [3.46 3.53] [11.66 12.04] [15.39 16.38]
fld 00 [2.55 2.70] [8.60 8.71] [10.53 10.74] [10.16 11.23]
fld 01 [2.26 2.38]*** [7.81 7.90] [9.19 9.38] [7.87 8.68]
fld 10 [2.61 2.76] [9.43 9.54] [10.77 11.03] [10.55 11.62]
fld 11 [2.27 2.42]*** [7.59 7.68] [9.10 9.29] [7.94 8.92]
parse 00 [4.83 5.44] [1.39 1.41] [27.28 28.09] [40.38 51.11]
parse 01 [4.87 5.52] [2.87 2.90] [27.89 28.64] [42.92 50.80]
parse 10 [4.90 5.59] [2.38 2.41] [27.74 28.48] [41.35 52.13]
parse 11 [4.91 5.59] [3.25 3.28] [29.50 30.21] [43.46 54.62]""",
    "table_6_4": """networks: vgg16
biwi FC1 [5.13 5.27] [4.12 4.20] [29.18 30.44] [37.10 39.03]
biwi CB5 [3.66 3.79]*** [4.33 4.41] [12.18 12.56] [18.77 20.20]
biwi CB4 [4.88 5.03] [4.32 4.40] [15.96 16.54] [30.95 32.71]
biwi CB3 [5.33 5.46]°°° [9.30 9.51] [33.48 34.52] [38.66 40.34]
fld FC1 [3.32 3.47] [4.00 4.04] [16.02 16.29] [16.56 18.25]
fld CB5 [2.61 2.76]*** [9.43 9.54] [10.77 11.03] [10.55 11.62]
fld CB4 [2.85 3.10] [6.31 6.40] [7.79 7.97] [12.52 14.45]
fld CB3 [3.48 3.74]°°° [10.83 10.98] [11.80 12.05] [18.52 21.96]
parse FC1 [5.50 6.31]° [1.31 1.33] [37.29 38.33] [49.61 63.18]
parse CB5 [4.90 5.59]*** [2.38 2.41] [27.74 28.48] [41.35 52.13]
parse CB4 [4.92 5.87] [2.42 2.46] [29.91 30.61] [43.04 57.09]
parse CB3 [5.38 6.13] [2.90 2.95] [37.49 38.26] [49.21 65.75]""",
    "table_6_5": """networks: resnet50
biwi CB5 [8.69 8.90]°°° [32.57 33.17] [140 145.1] [102.5 107.8]
biwi CB4 [3.40 3.51]*** [0.87 0.89] [17.85 18.43] [15.98 16.86]
biwi CB3 [3.60 3.71] [1.25 1.27] [21.49 22.25] [17.15 18.14]
biwi CB2 [4.17 4.30] [1.41 1.43] [26.31 27.18] [24.19 25.34]
fld CB5 [8.79 9.30]°°° [114.6 116.2] [120.2 123.1] [113.1 127.1]
fld CB4 [2.21 2.31] [4.48 4.52] [8.10 8.24] [7.36 8.01]
fld CB3 [1.96 2.05]*** [5.21 5.25] [6.85 6.95] [5.79 6.39]
fld CB2 [2.04 2.14] [5.10 5.16] [7.00 7.13] [6.28 6.89]
parse CB5 [8.27 9.28]°°° [54.22 54.99] [77.32 78.88] [102.5 132.5]
parse CB4 [5.07 5.86] [0.90 0.91] [31.74 32.54] [44.85 56.78]
parse CB3 [4.86 5.68]*** [0.64 0.64] [29.40 30.21] [43.58 55.71]
parse CB2 [5.02 5.84] [0.84 0.85] [30.48 31.29] [45.65 61.04]""",
    "table_6_6": """networks: vgg16
biwi FC2 [3.66 3.79]*** [4.33 4.41] [12.18 12.56] [18.77 20.20]
biwi FC1 [5.17 5.31]°°° [9.49 9.66] [17.84 18.40] [36.32 38.53]
biwi CB5 [4.64 4.75] [5.38 5.47] [16.96 17.49] [28.84 29.85]
fld FC2 [2.61 2.76]*** [9.43 9.54] [10.77 11.03] [10.55 11.62]
fld FC1 [3.51 3.68] [9.87 10.00] [12.98 13.23] [18.22 19.97]
fld CB5 [3.61 3.82]°° [16.55 16.74] [18.49 18.84] [19.00 21.38]
parse FC2 [4.90 5.59]** [2.38 2.41] [27.74 28.48] [41.35 52.13]
parse FC1 [4.99 5.66] [2.61 2.64] [30.13 30.74] [43.25 55.67]
parse CB5 [5.58 6.14]°°° [2.83 2.85] [34.46 35.12] [52.62 61.34]""",
    "table_6_7": """networks: resnet50
biwi GAP [3.60 3.71]*** [1.25 1.27] [21.49 22.25] [17.15 18.14]
biwi CB5 [3.61 3.73] [0.71 0.72] [15.42 15.92] [17.60 18.55]
fld GAP [1.96 2.05] [5.21 5.25] [6.85 6.95] [5.79 6.39]
fld CB5 [1.61 1.70]*** [1.77 1.79] [4.81 4.90] [3.98 4.36]
parse GAP [4.86 5.68]*** [0.64 0.64] [29.30 30.09] [43.58 55.71]
parse CB5 [5.56 6.24] [0.48 0.48] [36.76 37.61] [54.69 67.21]""",
    "table_6_8": """networks: vgg16 resnet50
biwi gmp [3.97 4.08] [4.03 4.11] [18.25 18.99] [21.19 22.38]
    | [3.64 3.75] [1.48 1.50] [20.62 21.23] [17.80 18.88]
biwi gap [3.99 4.09] [2.75 2.80] [20.71 21.40] [21.03 22.07]
    | [3.60 3.71]*** [1.25 1.27] [21.49 22.25] [17.15 18.14]
biwi flatten [3.66 3.79]*** [4.33 4.41] [12.18 12.56] [18.77 20.20]
    | - - - -
fld gmp [2.50 2.64]*** [3.02 3.06] [7.65 7.81] [9.56 11.07]
    | [1.75 1.82]*** [2.17 2.19] [5.21 5.30] [4.67 5.22]
fld gap [2.53 2.67]** [5.18 5.23] [9.06 9.22] [9.69 10.64]
    | [1.96 2.05] [5.21 5.25] [6.85 6.95] [5.79 6.39]
fld flatten [2.61 2.76] [9.43 9.54] [10.77 11.03] [10.55 11.62]
    | - - - -
parse gmp [5.55 6.06] [1.17 1.18] [30.00 30.67] [52.17 61.86]
    | [5.74 6.51] [0.89 0.90] [36.39 37.17] [54.63 69.10]
parse gap [5.61 6.07] [1.48 1.50] [31.46 32.15] [51.33 60.57]
    | [4.86 5.68]*** [0.64 0.64] [29.30 30.09] [43.58 55.71]
parse flatten [4.90 5.59]*** [2.38 2.41] [27.74 28.48] [41.35 52.13]
    | - - - -""",
    "table_6_9": """networks: vgg16 resnet50
biwi yes [3.66 3.79]*** [4.33 4.41] [12.18 12.56] [18.77 20.20]
    | [3.60 3.71]*** [2.38 2.41] [27.74 28.48] [17.15 18.14]
biwi no [5.49 5.67] [9.09 9.36] [24.22 25.61] [42.55 45.73]
    | [4.46 4.57] [1.39 1.42] [19.70 20.83] [27.34 28.60]
fld yes [2.61 2.76]*** [9.43 9.54] [10.77 11.03] [10.55 11.62]
    | [1.96 2.05]*** [5.21 5.25] [6.85 6.95] [5.79 6.39]
fld no [3.06 3.24] [14.13 14.38] [15.29 15.73] [14.28 15.68]
    | [2.05 2.13] [4.41 4.46] [7.04 7.20] [6.43 7.15]
parse yes [4.90 5.59]*** [2.38 2.41] [27.74 28.48] [41.35 52.13]
    | [4.86 5.68]*** [0.64 0.64] [29.40 30.21] [43.58 55.71]
parse no [5.08 5.76] [2.31 2.36] [28.98 30.14] [45.15 57.08]
    | [5.88 6.62] [1.14 1.16] [42.99 44.38] [59.30 77.70]""",
    "table_6_10": """networks: vgg16 resnet50
biwi 128-muPad [3.93 4.02] [5.89 6.00] [15.34 15.85] [21.13 21.94]
    | [3.47 3.55] [1.05 1.06] [18.71 19.35] [16.41 17.13]
biwi 128-Re [3.87 3.97] [4.98 5.06] [13.23 13.75] [19.80 20.79]
    | [3.18 3.25] [0.97 0.98] [16.37 16.91] [13.63 14.25]
biwi 128-0Pad [3.97 4.05] [7.83 7.98] [15.55 16.09] [21.51 22.31]
    | [3.20 3.28] [1.52 1.55] [17.94 18.52] [14.45 15.03]
biwi 64-muPad [4.48 4.63] [6.09 6.22] [21.52 22.31] [27.91 29.77]
    | [3.34 3.47] [1.45 1.47] [21.18 21.99] [15.55 16.73]
biwi 64-Re [4.06 4.21] [6.79 6.92] [15.05 15.59] [22.72 24.32]
    | [2.98 3.07]** [0.99 1.00] [13.18 13.66] [12.20 12.90]
biwi 64-0Pad [4.80 5.02]°°° [12.15 12.40] [19.35 20.05] [32.72 35.33]
    | [3.29 3.42] [3.34 3.40] [19.21 20.01] [14.91 16.02]
biwi 224 [3.66 3.79]*** [4.33 4.41] [12.18 12.56] [18.77 20.20]
    | [3.60 3.71]°°° [1.25 1.27] [21.49 22.25] [17.15 18.14]
fld eps-0 [2.25 2.36]*** [7.61 7.69] [8.94 9.11] [7.69 8.57]
    | [1.63 1.73]*** [2.41 2.44] [5.07 5.16] [4.23 4.63]
fld eps-5 [2.61 2.76] [9.43 9.54] [10.77 11.03] [10.55 11.62]
    | [1.96 2.05] [5.21 5.25] [6.85 6.95] [5.79 6.39]
fld eps-15 [2.35 2.48] [8.42 8.50] [9.88 10.07] [8.37 9.36]
    | [2.00 2.08] [4.48 4.53] [6.59 6.70] [5.95 6.43]
fld eps-50 [2.96 3.17]°°° [11.68 11.82] [13.33 13.60] [13.32 15.31]
    | [2.59 2.72]°°° [7.12 7.18] [9.92 10.07] [10.11 11.20]
parse squash-muPad [9.99 11.52]°°° [8.47 8.62] [114.5 117.5] [161.4 226.1]
    | [11.61 13.63]°°° [4.29 4.35] [180.7 185.8] [235.3 311.5]
parse squash-0Pad [9.72 11.13] [9.77 9.95] [116.1 119.2] [165.3 212.9]
    | [10.90 12.54] [3.34 3.39] [158.5 163.7] [207.9 279.6]
parse keep-muPad [8.54 9.56]*** [6.22 6.35] [106.9 109.4] [125.5 158.7]
    | [9.30 11.28]*** [2.83 2.87] [140.3 144.5] [160.8 218.3]
parse keep-0Pad [8.39 9.33]*** [8.23 8.39] [111.9 115.3] [120.9 152.9]
    | [9.15 10.82]*** [3.35 3.39] [136.6 140.7] [151.7 194.1]
parse 120x80 [9.55 11.34] [12.05 12.23] [130.6 134.3] [161.0 215.8]
    | [9.14 10.57]*** [3.40 3.45] [136.5 140.4] [155.4 204.7]""",
}

_NETWORK_NAMES = {"vgg16": "VGG-16", "resnet50": "ResNet-50"}
_CELL = re.compile(r"\[[^\]]*\][*°]*|-")
_INTERVAL = re.compile(r"^\[\s*([-\d.]+)\s+([-\d.]+)\s*\]([*°]*)$")


def interval(cell: str) -> tuple[float, float, str]:
    """``"[3.66 3.79]***"`` → ``(3.66, 3.79, "***")``; ``"-"`` → ``(nan, nan, "")``.

    Raises
    ------
    ValueError
        When the cell is neither an interval nor ``"-"``.
    """
    cell = str(cell).strip()
    if cell in ("-", "–", ""):
        return (float("nan"), float("nan"), "")
    m = _INTERVAL.match(cell)
    if m is None:
        raise ValueError(f"not an interval cell like '[3.66 3.79]***': {cell!r}")
    return (float(m.group(1)), float(m.group(2)), m.group(3))


def _parse(name: str, raw: str) -> pd.DataFrame:
    header, *physical = raw.strip().splitlines()
    lines: list[str] = []
    for text in physical:  # a line starting with "|" continues a row with the next network
        if text.strip().startswith("|"):
            lines[-1] += " " + text.strip()[1:]
        else:
            lines.append(text)
    networks = header.split(":", 1)[1].split()
    rows, index = [], []
    for number, line in enumerate(lines, start=2):
        problem, variant, rest = line.split(" ", 2)
        cells = _CELL.findall(rest)
        if len(cells) != 4 * len(networks):
            raise ValueError(
                f"{name}, line {number}: {len(cells)} cells, expected {4 * len(networks)}"
            )
        rows.append(cells)
        index.append((problem, variant))
    columns = pd.MultiIndex.from_product(
        [[_NETWORK_NAMES[n] for n in networks], list(MSE_COLUMNS)], names=["network", "column"]
    )
    return pd.DataFrame(
        rows, index=pd.MultiIndex.from_tuples(index, names=["problem", "variant"]), columns=columns
    )


#: Tables 6.2–6.10 as printed: index (problem, variant), columns (network, column), text cells.
THESIS_TABLES: dict[str, pd.DataFrame] = {name: _parse(name, raw) for name, raw in _RAW.items()}


def thesis_table(name: str) -> pd.DataFrame:
    """A copy of :data:`THESIS_TABLES` ``[name]`` (``"table_6_2"`` … ``"table_6_10"``)."""
    if name not in THESIS_TABLES:
        raise KeyError(f"no thesis table {name!r}; there are {sorted(THESIS_TABLES)}")
    return THESIS_TABLES[name].copy()


def _published(rows: dict[str, list], columns: list[str]) -> pd.DataFrame:
    frame = pd.DataFrame.from_dict(rows, orient="index", columns=columns)
    frame.index.name = "method"
    return frame


#: Tables 6.11–6.13: the published methods (``source`` = ``quoted``, the respective papers'
#: numbers as the thesis quotes them) and the thesis's own baselines (``source`` = ``thesis``,
#: "median/best" of five runs). "—" where the paper gives no number.
PUBLISHED: dict[str, pd.DataFrame] = {
    "table_6_11": _published(
        {
            "Sun et al. [166]": ["quoted", 0.67, 0.33, 0.00, 1.16, 0.67, 0.57],
            "VGG-16 ε-50": [
                "thesis",
                "11.65/7.23",
                "9.64/6.83",
                "16.47/13.65",
                "10.04/10.04",
                "12.45/8.43",
                "12.05/9.24",
            ],
            "ResNet-50 ε-50": [
                "thesis",
                "10.44/4.02",
                "6.83/4.02",
                "5.22/7.63",
                "6.43/6.02",
                "6.83/5.22",
                "7.15/5.38",
            ],
            "VGG-16 ε-0": [
                "thesis",
                "1.20/0.80",
                "0.40/0.00",
                "3.21/2.41",
                "3.61/2.81",
                "3.61/2.41",
                "2.41/1.69",
            ],
            "ResNet-50 ε-0": [
                "thesis",
                "0.80/1.20",
                "0.00/0.00",
                "0.00/0.40",
                "2.01/0.80",
                "1.20/1.20",
                "0.80/0.72",
            ],
        },
        ["source", "Left Eye", "Right Eye", "Nose", "Left Mouth", "Right Mouth", "Average"],
    ),
    "table_6_12": _published(
        {
            "Andriluka et al. [4]": ["quoted", 72.7, 86.3, 66.3, 60.0, 54.0, 35.6, 59.2],
            "Yang & Ramanan [188]": ["quoted", 82.4, 82.9, 68.8, 60.5, 63.4, 42.4, 63.6],
            "Pishchulin et al. [133]": ["quoted", 77.6, 90.7, 80.0, 70.0, 59.3, 37.1, 66.1],
            "Johnson et al. [80]": ["quoted", 76.8, 87.6, 74.7, 67.1, 67.3, 45.8, 67.4],
            "OuYang et al. [131]": ["quoted", 89.3, 89.3, 78.0, 72.0, 67.8, 47.8, 71.0],
            "Belagiannis et al. [9]": ["quoted", 91.7, 98.1, 84.2, 79.3, 66.1, 41.5, 73.2],
            "VGG-16 α-μPad": [
                "thesis",
                "68.85/70.49",
                "85.25/83.61",
                "77.05/79.51",
                "63.11/63.93",
                "45.90/45.08",
                "40.16/42.62",
                "60.66/61.64",
            ],
            "ResNet-50 α-μPad": [
                "thesis",
                "57.4/65.6",
                "68.9/73.8",
                "71.3/74.6",
                "55.7/62.3",
                "39.3/45.1",
                "36.1/41.0",
                "53.1/58.5",
            ],
            "VGG-16 α-0Pad": [
                "thesis",
                "77.05/68.85",
                "90.16/88.52",
                "80.33/81.15",
                "63.11/67.21",
                "50.82/52.46",
                "44.26/50.00",
                "64.43/65.90",
            ],
            "ResNet-50 120×80": [
                "thesis",
                "67.2/68.9",
                "78.7/80.3",
                "77.9/77.9",
                "65.6/63.9",
                "45.1/50.0",
                "46.7/45.9",
                "61.6/62.1",
            ],
        },
        [
            "source",
            "Head",
            "Torso",
            "Upper Legs",
            "Lower Legs",
            "Upper Arms",
            "Lower Arms",
            "Full Body",
        ],
    ),
    "table_6_13": _published(
        {
            "Liu et al. [105]": ["quoted", 6.1, 6.0, 5.7, 5.94],
            "Mukherjee et al. [119]": ["quoted", 5.18, 5.67, "—", 5.43],
            "Drouard et al. [44]": ["quoted", 5.43, 4.24, 4.13, 4.60],
            "Lathuilière et al. [93]": ["quoted", 4.68, 3.12, 3.07, 3.62],
            "Liu et al. [105] (extra data)": ["quoted", 4.5, 4.3, 2.4, 3.73],
            "VGG-16 64-0Pad": ["thesis", "10.11/4.75", "4.70/3.82", "4.16/4.18", "6.33/4.25"],
            "ResNet-50 224": ["thesis", "4.73/4.53", "2.96/3.49", "4.91/4.10", "4.20/4.04"],
            "VGG-16 224": ["thesis", "4.51/4.02", "4.68/3.74", "3.22/3.28", "4.14/3.68"],
            "ResNet-50 64-Re": ["thesis", "5.98/5.22", "2.39/2.37", "3.93/4.04", "4.10/3.88"],
        },
        ["source", "Pitch", "Yaw", "Roll", "Mean"],
    ),
}
