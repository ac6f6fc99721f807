/* The search page, opened from a folder (a file:// address): the browser lets a page read no other
 * file there, so the results list the pages without the excerpt of each. Say so above the results. */
document.addEventListener("DOMContentLoaded", () => {
  const results = document.getElementById("search-results");
  if (location.protocol !== "file:" || !results) return;
  const note = document.createElement("p");
  note.className = "search-offline-note";
  note.textContent =
    document.documentElement.lang === "fa"
      ? "این کتاب از یک پوشه باز شده است: نتایج جستجو فقط نام صفحه‌ها را نشان می‌دهند، بی‌گزیده‌ای از متن. " +
        "برای دیدن گزیده‌ها کتاب را از راه HTTP باز کنید، مثلاً با python -m http.server در پوشهٔ کتاب."
      : "Opened from a folder, the results list the pages without an excerpt of each (a browser lets a " +
        "page read no other file there). Served over HTTP, for example with python -m http.server in the " +
        "book's folder, they show excerpts.";
  results.before(note);
});
