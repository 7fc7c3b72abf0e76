" Vim syntax file
" Language:    .react reaction specs (reactc; docs/language.md)
" Maintainer:  the reactc project
"
" The keyword, builtin and type lists follow grammar/react.lark and the checker
" (reactc/checks/model.py); tests/editors/test_vim.py fails when they drift apart.

if exists("b:current_syntax")
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

syn case match
" Block comments may span many lines and specs are short: parse from the top.
syn sync fromstart

" Operators first, so that the comments below win where both start ('//', '/*').
syn match reactOperator "->\|\.\.\|[-+]=\|[-+*/%]\|[=!<>]=\|[<>=]"

" Declarations: the word, then the name it declares, then ': type' where one may follow.
syn keyword reactDeclaration controller const param effector receptor memory virtual task reaction
      \ require nextgroup=reactDeclName skipwhite
syn keyword reactDeclaration period on partition
syn keyword reactModifier main atomic
syn keyword reactConditional if then else
syn keyword reactControl step steps repeat until otherwise fault continue
syn keyword reactControl halt nextgroup=reactHaltKind skipwhite
syn keyword reactKeyword from
syn keyword reactKeyword as nextgroup=reactDeclName skipwhite
syn keyword reactLogical and or not
syn keyword reactBoolean true false
syn keyword reactBuiltin abs atan2 bits ceil clamp cos fall floor max min rise sin sqrt tan
syn keyword reactBuiltinVar dt time
" A requirement's formula words: keywords inside a formula only, to the language; here they
" are highlighted everywhere, 'subspace' before == or != (they differ only where a spec names
" something so).
syn keyword reactTemporal once historically always eventually since prev inf
syn match reactTemporal "\<subspace\>\ze\s*[=!]="

syn match reactDeclName "\h\w*" contained nextgroup=reactTypeColon skipwhite
syn match reactTypeColon ":" contained nextgroup=reactType skipwhite
syn keyword reactType bool int real contained
syn keyword reactHaltKind ok error contained

" A subspace of a partition: its name first on the line (or after '{' or ';'), then ':'.
syn match reactSubspace "\%(^\|[{;]\)\s*\zs\h\w*\ze\s*:"
" The period's unit: the last word of the period statement.
syn match reactUnit "\%(\<period\>[^;]*\)\@<=\<\%(ms\|us\|s\)\>\ze\s*\%(;\|//\|/\*\|$\)"
" A component: the name right after a dot is no builtin (a keyword there stays one). The
" match starts at the dot, before the builtin keyword could.
syn match reactComponent "\.\h\w*" contains=reactDeclaration,reactModifier,reactConditional,reactControl,reactKeyword,reactLogical,reactBoolean

" Numbers, as the lexer reads them: binary, hex, then decimal (a '.' or an exponent: real).
syn match reactNumber "\<\d\+"
syn match reactFloat "\<\d\+\%(\.\d\+\%([eE][+-]\=\d\+\)\=\|[eE][+-]\=\d\+\)"
syn match reactNumber "\<0[bB][01]\+"
syn match reactNumber "\<0[xX]\x\+"

syn region reactString start=+"+ skip=+\\.+ end=+"+ end=+$+ oneline contains=reactEscape
syn match reactEscape "\\." contained

syn keyword reactTodo TODO FIXME XXX contained
syn match reactComment "//.*$" contains=reactTodo,@Spell
syn region reactBlockComment start="/\*" end="\*/" contains=reactTodo,@Spell

hi def link reactOperator     Operator
hi def link reactDeclaration  Keyword
hi def link reactModifier     StorageClass
hi def link reactConditional  Conditional
hi def link reactControl      Statement
hi def link reactKeyword      Keyword
hi def link reactLogical      Operator
hi def link reactBoolean      Boolean
hi def link reactBuiltin      Function
hi def link reactBuiltinVar   Special
hi def link reactTemporal     Operator
hi def link reactDeclName     Identifier
hi def link reactType         Type
hi def link reactHaltKind     Constant
hi def link reactSubspace     Label
hi def link reactUnit         Special
hi def link reactNumber       Number
hi def link reactFloat        Float
hi def link reactString       String
hi def link reactEscape       SpecialChar
hi def link reactTodo         Todo
hi def link reactComment      Comment
hi def link reactBlockComment Comment

let b:current_syntax = "react"

let &cpo = s:cpo_save
unlet s:cpo_save
