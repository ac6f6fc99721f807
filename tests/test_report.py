"""The slide comparison's two faces: plain text for the terminal, an HTML table for Jupyter and the book."""

import re

from photolib.report import HTML_DIFFERS_STYLE, SlideComparison, compare_with_slide, html_table


def table() -> SlideComparison:
    return compare_with_slide(
        [0.09301, -0.009934, 1260.0004], ["0.0930", "-0.00999", "1260"], labels=["L1", "L5", "X <m>"], title="A & B"
    )


def test_text_form_unchanged():
    assert repr(table()) == str(table())
    assert repr(table()).splitlines() == [
        "A & B",
        "entry  computed    slide     difference",
        "L1       0.093010    0.0930    0.000010",
        "L5     -0.0099340  -0.00999   0.0000560  <- differs",
        "X <m>     1260.00      1260        0.00",
        "1 of 3 entries differ from the slide at its printed precision",
    ]


def test_html_is_a_table_with_one_row_per_entry():
    html = table()._repr_html_()
    assert html == html_table(table())
    assert html.startswith('<table class="photolib-slide-comparison"') and html.endswith("</table>")
    assert html.count("<tr") == 1 + 3 + 1  # head, entries, summary
    assert "<caption" in html and "A &amp; B" in html  # the title, escaped
    assert "X &lt;m&gt;" in html  # labels escaped
    assert "1 of 3 entries differ from the slide at its printed precision" in html


def test_html_highlights_only_the_differing_entry():
    html = table()._repr_html_()
    rows = re.findall(r"<tr[^>]*>.*?</tr>", html, flags=re.S)
    differing = [r for r in rows if 'class="differs"' in r]
    assert len(differing) == 1 and ">L5<" in differing[0]
    assert differing[0].count('class="differs"') == 2  # computed and slide cells
    assert differing[0].count(HTML_DIFFERS_STYLE) == 2  # inline, so it shows without a stylesheet
    assert sum(r.count(HTML_DIFFERS_STYLE) for r in rows) == 2


def test_html_respects_the_printed_precision():
    html = table()._repr_html_()
    # the slide's text exactly as printed; computed and difference with two more decimals
    for text in (">0.0930<", ">-0.00999<", ">1260<", ">0.093010<", ">-0.0099340<", ">0.0000560<", ">1260.00<"):
        assert text in html


def test_html_is_deterministic_and_agrees_without_title():
    t = compare_with_slide([[1.0, 2.0]], [["1.0", "2.00"]])
    assert t._repr_html_() == compare_with_slide([[1.0, 2.0]], [["1.0", "2.00"]])._repr_html_()
    assert "<caption" not in t._repr_html_()
    assert "differs" not in t._repr_html_()
    assert "all entries agree with the slide at its printed precision" in t._repr_html_()
    assert ">[1,2]<" in t._repr_html_()
