(function () {
  "use strict";
  var root = document.documentElement;
  var errors = [];
  function record(kind, text) {
    errors.push(kind + ": " + String(text));
    root.setAttribute("data-mrscore-errors", JSON.stringify(errors));
  }
  root.setAttribute("data-mrscore-errors", "[]");
  window.addEventListener("error", function (e) {
    record("error", e.message || (e.target && (e.target.src || e.target.tagName)) || "error");
  }, true);
  window.addEventListener("unhandledrejection", function (e) { record("rejection", e.reason); });
  document.addEventListener("securitypolicyviolation", function (e) {
    record("csp", e.violatedDirective + " " + (e.blockedURI || ""));
  });
  var consoleError = console.error;
  console.error = function () {
    record("console", Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  };

  function copyText(text, button) {
    function done() { button.textContent = "copied"; }
    if (navigator.clipboard && window.isSecureContext) {
      navigator.clipboard.writeText(text).then(done, function () { fallback(); });
    } else {
      fallback();
    }
    function fallback() {
      var area = document.createElement("textarea");
      area.value = text;
      document.body.appendChild(area);
      area.select();
      try { document.execCommand("copy"); done(); } catch (err) { button.textContent = "select and copy"; }
      document.body.removeChild(area);
    }
  }

  function cellKey(cell) {
    var v = cell.getAttribute("data-v");
    if (v !== null && v !== "" && !isNaN(Number(v))) { return [0, Number(v)]; }
    var t = cell.textContent.trim();
    return t === "" ? [2, ""] : [1, t.toLowerCase()];
  }

  function sortBy(table, index, th) {
    var body = table.tBodies[0];
    var ascending = th.getAttribute("aria-sort") !== "ascending";
    var heads = table.tHead.rows[0].cells;
    for (var i = 0; i < heads.length; i++) { heads[i].removeAttribute("aria-sort"); }
    th.setAttribute("aria-sort", ascending ? "ascending" : "descending");
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var ka = cellKey(a.cells[index]), kb = cellKey(b.cells[index]);
      if (ka[0] !== kb[0]) { return ka[0] - kb[0]; }
      var c = ka[1] < kb[1] ? -1 : (ka[1] > kb[1] ? 1 : 0);
      return ascending ? c : -c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
  }

  function ready() {
    Array.prototype.forEach.call(document.querySelectorAll("button.copy"), function (b) {
      b.addEventListener("click", function () {
        var target = document.getElementById(b.getAttribute("data-target"));
        if (target) { copyText(target.textContent, b); }
      });
    });
    Array.prototype.forEach.call(document.querySelectorAll("table.sortable"), function (t) {
      var heads = t.tHead ? t.tHead.rows[0].cells : [];
      Array.prototype.forEach.call(heads, function (th, i) {
        th.setAttribute("tabindex", "0");
        th.addEventListener("click", function () { sortBy(t, i, th); });
        th.addEventListener("keydown", function (e) { if (e.key === "Enter") { sortBy(t, i, th); } });
      });
    });
    root.setAttribute("data-mrscore-tables", String(document.querySelectorAll("table").length));
  }

  function loaded() {
    var imgs = document.querySelectorAll("img");
    var ok = 0;
    Array.prototype.forEach.call(imgs, function (img) {
      if (img.complete && img.naturalWidth > 0) { ok++; } else { record("image", img.alt); }
    });
    root.setAttribute("data-mrscore-images", ok + "/" + imgs.length);
    root.setAttribute("data-mrscore-ready", "1");
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", ready);
  } else {
    ready();
  }
  window.addEventListener("load", loaded);
})();
