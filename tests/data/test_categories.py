import csv
from collections import Counter

import pytest

from fogl.data.categories import (
    DEFAULT_MAP,
    ROBOT_CATEGORIES,
    TABLE_I,
    load_category_map,
    recategorise,
    table_i_markdown,
)
from fogl.errors import DataError

# Images per object name in the real extended Cornell dataset (its z.txt; 885 images), as given in
# the project's issue. Kept here, independent of the shipped map, so the test can fail.
REAL_COUNTS = """\
Aluminum_Can 12, Apple 4, Bag_Clip 4, Banagrams_Game 4, Banana 12, Baseball 2, Baseball_Cap 16,
Bell_Pepper 12, Bottle_Opener 4, Bowl 6, Box 20, Break_Fluid 4, Brush 4, Bug_Spray 8,
Calculator 12, Camera 8, Can_Opener 8, Candle 16, Candy_Bar 24, Caribiner 1, Chalk 9,
Computer_Mouse 12, Cork_Screw 4, Deck_of_Cards 8, Dental_Floss 4, Deodorant 12, Ear_of_Corn 4,
Flashlight 16, Flip_Flop 16, Flower_Pot 9, Frisbee 5, Glasses_Case 4, Goggles 8, Guitar_Capo 8,
Hair_Brush 4, Hand_Lamp 4, Headphones 4, Ipod 4, Kiwi 4, Laptop_Charger 16, Large_Spoon 10,
Lemon 4, Light_Bulb 6, Lime 4, Lollipop 3, Lotion 8, Mango 4, Marker 16, Mirror 4, Motor_Oil 4,
Mug 16, Nail_Polish 12, Onion 8, Orange 4, Padlock 16, Paint_Bottle 12, Peeler 4,
Pez_Dispenser 20, Phone 12, Photo_Album 11, Plastic_Cup 8, Plum 4, Potato 4, Potato_Masher 4,
Razor 24, Remote_Controller 14, Retainer_Case 2, Ribbon 13, Rolling_Pin 8, Scissors 28,
Screwdriver 12, Shampoo 8, Shoe 24, Spatula 12, Spices_Bottle 20, Sponge 16, Squash 4,
Squeegee 4, Stapler 8, Steering_Fluid 4, Straw_Hat 6, Sun_Glasses 28, Sunblock 12, Tape 18,
Tennis_Can 4, Thread 12, Thread_Spool 6, Tomato 4, Toothbrush 24, Toothpaste 16, Umbrella 12,
Whiteout 4, Wire_Whisk 4"""
PAPER_TABLE_I = {
    "bottle": 71,
    "box": 28,
    "cooking": 35,
    "cup&bowl": 44,
    "fruits": 76,
    "shaver": 24,
    "snack": 27,
    "sponge": 16,
    "toothbrush": 24,
    "toothpaste": 24,
    "can": 12,
    "home_others": 35,
    "cap": 22,
    "electronics": 86,
    "glasses": 36,
    "scissors": 28,
    "lock": 17,
    "pen": 44,
    "shoes": 40,
    "tape": 31,
    "tools": 32,
    "office_others": 133,
}


def real_object_names() -> dict[int, str]:
    """A z.txt-like image -> name map with the real dataset's counts (ids are arbitrary here)."""
    names, image_id = {}, 100
    for item in REAL_COUNTS.replace("\n", " ").split(","):
        name, n = item.split()
        for _ in range(int(n)):
            names[image_id] = name
            image_id += 1
    return names


def test_real_counts_reproduce_table_i():
    names = real_object_names()
    assert len(names) == 885
    counts = Counter(c.category for c in recategorise(names, load_category_map()).values())
    assert dict(counts) == PAPER_TABLE_I
    large = Counter(c.large for c in recategorise(names, load_category_map()).values())
    assert large == {"home": 416, "office": 469}


def test_table_constants_match_the_paper():
    assert {key: n for _, key, n in TABLE_I} == PAPER_TABLE_I
    assert len(ROBOT_CATEGORIES) == 20


def test_shipped_image_counts_match_the_real_dataset():
    with DEFAULT_MAP.open() as f:
        shipped = {row["object_name"]: int(row["cornell_images"]) for row in csv.DictReader(f)}
    assert shipped == Counter(real_object_names().values())


def test_markdown_table_marks_mismatches():
    md = table_i_markdown(Counter({**PAPER_TABLE_I, "bottle": 70}))
    assert "bottle 70 (paper 71)" in md and "home 415 (paper 416)" in md
    assert "(paper" not in table_i_markdown(Counter(PAPER_TABLE_I))


def test_unknown_object_name_is_named():
    with pytest.raises(
        DataError,
        match=r"1 object name\(s\) missing from the category map: 'Teapot' \(image 0101\)",
    ):
        recategorise({100: "Mug", 101: "Teapot"}, load_category_map())


def test_bad_map_file(tmp_path):
    f = tmp_path / "map.csv"
    f.write_text("object_name,large_category,small_category\nMug,home,teapots\n")
    with pytest.raises(DataError, match=r"map.csv, line 2: home/teapots is not a Table I category"):
        load_category_map(f)
