#!/usr/bin/env python3
"""What a cheap camera's stream does to patches, made by Pillow (libjpeg, Pillow's own blur and
rotation): an image library independent of the one that renders them (Rust's image/imageproc).

    camera_stream.py FIXTURES OUT

FIXTURES is a folder of PNG patches with labels.csv (`habitbot render-fixtures`); OUT gets one
folder per transform, each with the changed PNGs and the same labels.csv, for
`habitbot evaluate-perception --fixtures OUT/<transform>`.
"""

import csv
import shutil
import sys
from io import BytesIO
from pathlib import Path

from PIL import Image, ImageFilter


def jpeg(quality):
    def apply(image):
        buffer = BytesIO()
        image.save(buffer, format="JPEG", quality=quality)
        buffer.seek(0)
        return Image.open(buffer).convert("RGB")

    return apply


def blur(radius):
    # Pillow's GaussianBlur radius is the kernel's standard deviation.
    return lambda image: image.filter(ImageFilter.GaussianBlur(radius))


def darken(image):
    return image.point(lambda value: value // 2)


def rotate(degrees):
    # A crop from a wider frame has picture beyond its edges; the border's median stands in.
    def apply(image):
        width, height = image.size
        border = [image.getpixel((x, y)) for x in range(width) for y in (0, height - 1)]
        border += [image.getpixel((x, y)) for y in range(height) for x in (0, width - 1)]
        fill = tuple(sorted(channel)[len(channel) // 2] for channel in zip(*border))
        return image.rotate(degrees, resample=Image.Resampling.BICUBIC, fillcolor=fill)

    return apply


def dead_pixels(image):
    out = image.copy()
    width, height = out.size
    for k in range(12):
        # Spread by fixed steps, alternately stuck black and white (they stay where they are).
        x, y = (k * 29 + 5) % width, (k * 43 + 17) % height
        out.putpixel((x, y), (0, 0, 0) if k % 2 == 0 else (255, 255, 255))
    return out


TRANSFORMS = {
    "jpeg_q30": jpeg(30),
    "blur_2px": blur(2.0),
    "half_light": darken,
    "rotate_minus_5": rotate(-5.0),
    "rotate_plus_5": rotate(5.0),
    "dead_pixels_12": dead_pixels,
}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    source, out = Path(sys.argv[1]), Path(sys.argv[2])
    with open(source / "labels.csv", newline="") as labels:
        files = [row["file"] for row in csv.DictReader(labels)]
    for name, transform in TRANSFORMS.items():
        folder = out / name
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copy(source / "labels.csv", folder / "labels.csv")
        for file in files:
            with Image.open(source / file) as image:
                transform(image.convert("RGB")).save(folder / file)
    print(f"{len(files)} patches x {len(TRANSFORMS)} transforms in {out}")


if __name__ == "__main__":
    main()
