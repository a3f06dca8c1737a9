//! The run as JUnit XML, for CI systems that show test results: one test suite a case,
//! one test case a check (named by the check), a baseline regression or something not
//! compared.

use std::fmt::Write as _;

use texfrac_report::html_escape as esc;

use crate::Report;

/// `report` as a JUnit XML document. A failed check or a baseline regression is a
/// `<failure>`; what an exporter could not express is `<skipped>`, or a `<failure>` when
/// `strict`.
pub fn to_junit(report: &Report, strict: bool) -> String {
    let mut suites = String::new();
    let (mut tests, mut failures, mut skipped) = (0, 0, 0);
    for c in &report.cases {
        let mut body = String::new();
        let (mut t, mut f, mut s) = (0, 0, 0);
        for k in &c.checks {
            t += 1;
            let _ = write!(
                body,
                "    <testcase classname=\"texfrac.verify.{}\" name=\"{}\">",
                esc(&c.name),
                esc(k.name)
            );
            if !k.passed {
                f += 1;
                let _ = write!(
                    body,
                    "<failure message=\"{} = {:.4e}, limit {} {:.4e}\">{}</failure>",
                    esc(k.name),
                    k.value,
                    if k.at_least { "&gt;=" } else { "&lt;=" },
                    k.limit,
                    esc(&k.reason)
                );
            }
            body.push_str("</testcase>\n");
        }
        let regressions = c.baseline.iter().flat_map(|b| &b.regressions);
        for (i, g) in regressions.enumerate() {
            t += 1;
            f += 1;
            let _ = writeln!(
                body,
                "    <testcase classname=\"texfrac.verify.{}\" name=\"baseline-{i}\"><failure message=\"{}\"/></testcase>",
                esc(&c.name),
                esc(g)
            );
        }
        for (i, n) in c.not_compared.iter().enumerate() {
            t += 1;
            let verdict = if strict {
                f += 1;
                format!("<failure message=\"{}\"/>", esc(n))
            } else {
                s += 1;
                format!("<skipped message=\"{}\"/>", esc(n))
            };
            let _ = writeln!(
                body,
                "    <testcase classname=\"texfrac.verify.{}\" name=\"not-compared-{i}\">{verdict}</testcase>",
                esc(&c.name)
            );
        }
        let _ = write!(
            suites,
            "  <testsuite name=\"{}\" tests=\"{t}\" failures=\"{f}\" errors=\"0\" skipped=\"{s}\">\n{body}  </testsuite>\n",
            esc(&c.name)
        );
        (tests, failures, skipped) = (tests + t, failures + f, skipped + s);
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"texfrac verify\" tests=\"{tests}\" failures=\"{failures}\" errors=\"0\" skipped=\"{skipped}\">\n{suites}</testsuites>\n"
    )
}
